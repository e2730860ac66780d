"""What a solve gives and what is made of it: the modes (frequencies in every view, damping,
whirl, energies, shapes, error estimates), mode types, branch tracking, Campbell diagrams and
critical speeds with their margins, the rigid/elastic comparison, the paper's tables, plots."""
