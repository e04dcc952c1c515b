"""Readers for Nastran runs: f06 results, bdf decks, punch matrices. Depends on numpy only."""
