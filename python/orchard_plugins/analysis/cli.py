"""Placeholder until this sub-command lands; replaced wholesale by its owner."""


def register(subparsers):
    """Adds nothing yet."""
