"""Text to syntax tree (lark lives here and nowhere else), and the formatter.

The node types are in :mod:`.nodes`, one frozen dataclass per construct.
"""

from . import nodes
from .formatter import format_text
from .parser import MAX_DIGITS, MAX_TOKENS, parse, tokens
from .tree import Tree

__all__ = ["MAX_DIGITS", "MAX_TOKENS", "format_text", "nodes", "parse", "tokens", "Tree"]
