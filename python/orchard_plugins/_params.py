"""Setting a field of a core parameter struct (AStarParams, DWAParams, ...) from Python."""

__all__ = ["set_param", "preset_name"]


def preset_name(preset, owner: str) -> str:
    """The preset a planner or the tracker starts from: ``"improved"`` for None, else the string
    given (the core checks the name); anything else raises a one-line TypeError."""
    if preset is None:
        return "improved"
    if not isinstance(preset, str):
        raise TypeError(f"{owner}: preset must be a string ('improved' or 'traditional'), got {preset!r}")
    return preset


def _expected(current):
    if isinstance(current, bool):
        return "true or false"
    if isinstance(current, int):
        return "an integer"
    if isinstance(current, float):
        return "a number"
    members = getattr(type(current), "__members__", None)
    if members:
        return "one of " + ", ".join(sorted(members))
    return "a " + type(current).__name__


def set_param(params, name, value, owner):
    """``setattr(params, name, value)``; a value of the wrong type raises a one-line TypeError
    naming the parameter and the type it takes ("ImprovedAStar: parameter 'r_safe' must be a
    number, got 'far'") instead of pybind11's "incompatible function arguments" dump."""
    try:
        setattr(params, name, value)
    except TypeError:
        raise TypeError(f"{owner}: parameter {name!r} must be {_expected(getattr(params, name))}, "
                        f"got {value!r}") from None
