"""Figures: ``linear`` (Figs. 3-4, mode shapes, azimuthal modes) and ``postbuckling`` (Figs. 5-8, animations).
Each function takes result objects and returns a matplotlib figure; ``io.save_figure`` saves it."""
