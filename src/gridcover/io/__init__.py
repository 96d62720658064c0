"""Map readers and writers, one module per format."""

from gridcover.io.text import parse_text, read_text, write_text

__all__ = ["parse_text", "read_text", "write_text"]
