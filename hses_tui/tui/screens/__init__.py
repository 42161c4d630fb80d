"""The seven screens of the monitor (each a panel in one tabbed main view)."""
