"""Text to syntax tree (lark lives here and nowhere else), and the formatter."""

from .formatter import format_text
from .parser import MAX_DIGITS, MAX_TOKENS, parse, tokens
from .tree import Tree

__all__ = ["MAX_DIGITS", "MAX_TOKENS", "format_text", "parse", "tokens", "Tree"]
