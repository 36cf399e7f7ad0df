"""User-facing errors: each names the file, the key, the bad value and the fix."""

from __future__ import annotations


class XMorphError(Exception):
    """An error caused by user input. The CLI prints it as one paragraph and exits 1."""


class SpecError(XMorphError):
    """A problem in a spec file (robot, task or recipe YAML, or the MJCF it names).

    Args:
        file: path of the offending file.
        key: dotted key inside it (e.g. ``parts.FL_leg[2]``), or ``""`` for the whole file.
        problem: what is wrong, including the bad value.
        fix: what would be valid (e.g. the list of known names).
    """

    def __init__(self, file: str, key: str, problem: str, fix: str = ""):
        self.file, self.key, self.problem, self.fix = str(file), key, problem, fix
        where = f"{self.file}: {key}" if key else self.file
        message = f"{where}: {problem}"
        if fix:
            message += f" — {fix}"
        super().__init__(message)


class SpecErrors(XMorphError):
    """Several :class:`SpecError` found in one validation pass."""

    def __init__(self, errors: list[SpecError]):
        self.errors = list(errors)
        super().__init__("\n".join(str(e) for e in self.errors))


def run_script(main) -> None:
    """Exit with ``main()``'s status; bad input (an :class:`XMorphError`) exits 1 with its message on stderr, not a
    traceback. The entry point of scripts outside the CLI (``benchmarks/``)."""
    try:
        raise SystemExit(main())
    except XMorphError as exc:
        raise SystemExit(f"error: {exc}") from None


def closest(name: str, valid: list[str], n: int = 8) -> str:
    """Format the valid names for an error message, closest matches first."""
    import difflib

    near = difflib.get_close_matches(name, valid, n=3, cutoff=0.5)
    rest = [v for v in valid if v not in near]
    shown = near + rest[: max(0, n - len(near))]
    more = "" if len(valid) <= len(shown) else f", … ({len(valid)} in all)"
    prefix = f"did you mean {near[0]!r}? " if near else ""
    return f"{prefix}valid: {', '.join(map(repr, shown))}{more}"
