"""slung."""
