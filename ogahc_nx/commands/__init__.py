"""Subcommands of the ogahc-nx command line (see ogahc_nx.cli)."""
