"""The solved modes (containers): what a solve gives, in either form of eq. (17), and what is read
from it alone (views, damping, whirl, energies, shapes, mode types, error estimates).  Nothing
here solves; solve/ builds these, analyses/ use them."""
