"""Widgets of the pendant monitor."""
