"""Files: the sweep result store (CSV, atomic), particle snapshots (HDF5), run metadata."""
