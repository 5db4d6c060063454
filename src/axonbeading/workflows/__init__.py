"""Workflows on top of the layers: post-buckling runs, the perfect-axon onset and pitchfork, the shared
figure recipes, the paper's reproduction and its report.  The command line is a thin shell over these."""
