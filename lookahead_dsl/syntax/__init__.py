"""Text to syntax tree (lark lives here and nowhere else), and the formatter."""

from .formatter import format_text
from .parser import parse, tokens
from .tree import Tree

__all__ = ["format_text", "parse", "tokens", "Tree"]
