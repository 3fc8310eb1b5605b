"""A minimal third-party solver for swbench (see README.md)."""
