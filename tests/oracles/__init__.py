"""Reference implementations the fast checks are tested against (straightforward, slow)."""
