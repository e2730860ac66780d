"""What people would rather see than read: Campbell diagrams, mode shapes, the tuner's path,
Bode, polar and UCS plots (matplotlib, imported on the first plot)."""
