"""What people read: tables of modes and critical speeds, CSV files, the paper's tables as text."""
