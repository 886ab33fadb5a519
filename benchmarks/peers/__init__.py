"""Adapters that run mintraj and its peers on the same benchmark case."""
