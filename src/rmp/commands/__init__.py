"""One module per ``rmp`` sub-command; :mod:`rmp.cli` registers them."""
