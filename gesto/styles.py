"""The paper's two movement styles, defined once for every package: not careful (carefulness
0) and careful (carefulness 1), in that order, so a style's index is its carefulness. A leaf
module: it imports nothing, and ``planning`` and ``generative`` both read it."""

STYLES: tuple[str, str] = ("not_careful", "careful")
