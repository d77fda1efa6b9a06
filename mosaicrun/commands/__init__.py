"""One module per ``mosaic`` subcommand (see :mod:`mosaicrun.cli` for the protocol)."""
