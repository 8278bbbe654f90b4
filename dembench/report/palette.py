"""The figures' colours and short names per shape, shared by report/figures.py and report/emulated_figures.py."""
COLOR = {"sphere": "#1f77b4", "ellipsoid": "#d62728", "poly-ellipsoid": "#2ca02c"}
SHORT = {"sphere": "sphere", "ellipsoid": "ellipsoid", "poly-ellipsoid": "poly"}
