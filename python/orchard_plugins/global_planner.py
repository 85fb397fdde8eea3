"""Placeholder until this front end lands; replaced wholesale by its owner."""
__all__ = []
