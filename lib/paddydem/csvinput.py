"""A user's CSV (runs, plots, recordings) read the same way by every analysis command.

* every row has at most the header's number of fields (trailing empty ones are dropped):
  an extra field is an error, never a silent shift of the columns (a decimal comma);
* rows keep their physical line number as index (the header is line 1; blank lines count, as in
  a text editor, and are dropped), so every error names the line a user sees;
* column names and text cells are stripped of surrounding blanks ('CK ' and 'CK' are one
  treatment); a UTF-8 byte-order mark is ignored;
* every failure is a one-line ``ValueError`` naming the file, and the line and column where
  there is one.

>>> import io
>>> df, _ = read(io.BytesIO(b"group , y\\nCK ,1\\n\\nDT, x\\n"), name="t.csv")
>>> list(df.columns), df.index.tolist(), labels(df, "group", "t.csv").tolist()
(['group', 'y'], [2, 4], ['CK', 'DT'])
>>> numbers(df, "y", "t.csv")
Traceback (most recent call last):
...
ValueError: t.csv:4: column 'y' = 'x' is not a number
"""
import csv
import io

import numpy as np
import pandas as pd

__all__ = ["read", "numbers", "labels", "require", "unique"]


def read(path, name=None):
    """(DataFrame, raw bytes) of a CSV file (or a binary file object with ``name`` for
    messages); see the module docstring."""
    where = name or path
    try:
        raw = path.read() if hasattr(path, "read") else open(path, "rb").read()
    except FileNotFoundError:
        raise ValueError(f"{where}: no such file") from None
    except IsADirectoryError:
        raise ValueError(f"{where}: is a folder, not a CSV file") from None
    except OSError as exc:
        raise ValueError(f"{where}: cannot read ({exc.strerror or exc})") from None
    if isinstance(raw, str):
        raw = raw.encode()
    text = _decoded(raw, where)
    _check_fields(text, where)
    try:
        df = pd.read_csv(io.StringIO(text), skipinitialspace=True, skip_blank_lines=False,
                         dtype=str, keep_default_na=False, index_col=False)
    except pd.errors.EmptyDataError:
        raise ValueError(f"{where}: empty file") from None
    except pd.errors.ParserError as exc:
        raise ValueError(f"{where}: cannot read as CSV ({str(exc).splitlines()[0]})") from None
    df.columns = [str(c).strip() for c in df.columns]
    df = df.apply(lambda col: col.str.strip())
    df.index = range(2, 2 + len(df))
    blank = (df == "").all(axis=1)
    return df[~blank], raw


def _decoded(raw, where):
    r"""The file's text (UTF-8, a BOM dropped), decoded once for every check and for pandas.
    A file that is not UTF-8 text (a UTF-16 or GBK export of a spreadsheet) is one line naming
    the line and what to do.

    >>> _decoded("\ufefft,x\n".encode("utf-8"), "f.csv")
    't,x\n'
    >>> _decoded("t,x\n0,\u4e2d\n".encode("gbk"), "f.csv")
    Traceback (most recent call last):
    ValueError: f.csv:2: not UTF-8 text (byte 0xd6): save the file as UTF-8 (a spreadsheet's 'CSV UTF-8'); GBK or other code pages are not read
    """
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")) or b"\x00" in raw:
        # a byte-order mark, or the NUL bytes of UTF-16 text without one
        raise ValueError(f"{where}: UTF-16 (or other wide) text: save the file as UTF-8 (a "
                         "spreadsheet's 'CSV UTF-8')")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ValueError(f"{where}:{line}: not UTF-8 text (byte 0x{raw[exc.start]:02x}): save the "
                         "file as UTF-8 (a spreadsheet's 'CSV UTF-8'); GBK or other code pages "
                         "are not read") from None


def _check_fields(text, where):
    """Refuse a header naming a column twice, a row with more fields than the header, and a
    header that is one cell holding another separator. pandas reads a row's extra field as an
    index column and shifts every column by one without a word: a decimal comma ('0,5' in a
    comma-separated file) did exactly that."""
    rows = csv.reader(io.StringIO(text))
    try:
        header = next(rows)
    except (StopIteration, csv.Error):
        return
    names = [c.strip() for c in header]
    for i, c in enumerate(names):
        if c and c in names[:i]:
            # pandas renames the second 'y' to 'y.1', or (after stripping 'y ') leaves two
            raise ValueError(f"{where}:1: column {c!r} appears twice in the header")
    if len(header) == 1:
        for sep, name in ((";", "semicolons"), ("\t", "tabs")):
            if sep in header[0]:
                raise ValueError(f"{where}:1: the header is one column {header[0].strip()!r}: "
                                 f"fields must be separated by commas, not {name}")
    try:
        for line, row in enumerate(rows, start=2):
            if len(row) > len(header) and any(c.strip() for c in row[len(header):]):
                raise ValueError(f"{where}:{line}: {len(row)} fields, the header has "
                                 f"{len(header)} (a decimal comma? write decimals with '.')")
    except csv.Error:
        return                                   # pandas reports malformed quoting


def require(df, columns, where):
    """Raise naming the first of ``columns`` the table does not have."""
    for col in columns:
        if col not in df.columns:
            raise ValueError(f"{where}: no column '{col}' (columns: {', '.join(df.columns)})")


#: cells that mean "no value" where a column may have gaps (``numbers(allow_empty=True)``;
#: case ignored): what spreadsheets, trackers, MATLAB and pandas write for a missing value
MISSING_TOKENS = ("nan", "na", "n/a", "-", "null", "none")


def numbers(df, col, where, allow_empty=False):
    """Column ``col`` as floats (NaN where a cell is empty or one of :data:`MISSING_TOKENS`, if
    ``allow_empty``); a cell that is not a finite number is an error naming its line.

    >>> df, _ = read(io.BytesIO(b"y\\n1\\nNaN\\n-\\n"), name="t.csv")
    >>> numbers(df, "y", "t.csv", allow_empty=True).tolist()
    [1.0, nan, nan]
    """
    require(df, [col], where)
    text = df[col]
    if allow_empty:
        text = text.where(~text.str.lower().isin(MISSING_TOKENS), "")
    values = pd.to_numeric(text.where(text != ""), errors="coerce")
    bad = (values.isna() & (text != "")) | ~np.isfinite(values.fillna(0.0))
    if bad.any():
        line = int(bad.index[np.flatnonzero(bad.to_numpy())[0]])
        raise ValueError(f"{where}:{line}: column '{col}' = {text[line]!r} is not a number")
    if not allow_empty and values.isna().any():
        line = int(values.index[np.flatnonzero(values.isna().to_numpy())[0]])
        raise ValueError(f"{where}:{line}: column '{col}' is empty")
    return values.astype(float)


def unique(df, col, where, noun=None):
    """Raise naming the line of the first value of ``col`` that an earlier row has already
    (``noun``: what a value is, for the message; default "column '<col>' value").

    >>> df, _ = read(io.BytesIO(b"description\\nrun01\\nrun02\\nrun01\\n"), name="r.csv")
    >>> unique(df, "description", "r.csv", noun="run")
    Traceback (most recent call last):
    ...
    ValueError: r.csv:4: run 'run01' is listed twice
    """
    require(df, [col], where)
    twice = df[col][df[col].duplicated()]
    if len(twice):
        raise ValueError(f"{where}:{twice.index[0]}: {noun or f'column {col!r} value'} "
                         f"{twice.iloc[0]!r} is listed twice")


def labels(df, col, where):
    """Column ``col`` as stripped strings; an empty cell is an error naming its line."""
    require(df, [col], where)
    text = df[col]
    if (text == "").any():
        line = int(text.index[np.flatnonzero((text == "").to_numpy())[0]])
        raise ValueError(f"{where}:{line}: column '{col}' is empty")
    return text
