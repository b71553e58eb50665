"""Reading and writing JSK's EusLisp scene and task files (a subset of EusLisp, in Python or irteusgl)."""
