"""Reading the text files users hand the tools (scenarios, map YAML, waypoint lists)."""
from pathlib import Path

__all__ = ["NotUtf8Error", "read_utf8"]


class NotUtf8Error(ValueError):
    """The file is not UTF-8 text; the message says where the first bad byte is."""


def read_utf8(path) -> str:
    """The UTF-8 text of `path`. OSError as from open(); NotUtf8Error ("not UTF-8 text (byte
    0xff at offset 12)") for anything else, e.g. an image or a bag given by mistake, so callers
    can report it in one line with the file name."""
    data = Path(path).read_bytes()
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise NotUtf8Error(f"not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})") from None
