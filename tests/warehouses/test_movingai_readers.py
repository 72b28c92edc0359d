"""The Moving AI ``.map`` and ``.scen`` readers: formats, coordinates, malformed files."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from warehouses import MovingAIFormatError, Scenario, read_movingai_map, read_scenarios

MAP = "type octile\nheight 3\nwidth 4\nmap\n.@GS\nOTW.\n....\n"
SCEN = "version 1\n3\tt.map\t4\t3\t1\t0\t3\t2\t2.41421356\n"


def write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.write_text(text, newline="")
    return p


def test_read_map_terrain_and_orientation(tmp_path):
    grid = read_movingai_map(write(tmp_path, "t.map", MAP))
    assert grid.dtype == np.bool_ and grid.shape == (3, 4)
    # row 0 is the file's first map row; '.', 'G', 'S' passable; '@', 'O', 'T', 'W' blocked
    assert grid.astype(int).tolist() == [[0, 1, 0, 0], [1, 1, 1, 0], [0, 0, 0, 0]]


def test_read_map_crlf(tmp_path):
    crlf = read_movingai_map(write(tmp_path, "crlf.map", MAP.replace("\n", "\r\n")))
    assert np.array_equal(crlf, read_movingai_map(write(tmp_path, "lf.map", MAP)))


def test_read_scenarios(tmp_path):
    (s,) = read_scenarios(write(tmp_path, "t.scen", SCEN))
    # x is the column and y the row: start (x=1, y=0) is cell (0, 1)
    assert s == Scenario(3, "t.map", 4, 3, (0, 1), (2, 3), 2.41421356)


def test_read_scenarios_skips_blank_lines(tmp_path):
    assert len(read_scenarios(write(tmp_path, "t.scen", SCEN + "\n" + SCEN.split("\n", 1)[1]))) == 2


BAD_MAPS = {
    "no map line": "type octile\nheight 3\nwidth 4\n",
    "no height": "type octile\nwidth 4\nmap\n....\n",
    "non-integer width": "type octile\nheight 1\nwidth four\nmap\n....\n",
    "bad header line": "type octile\nheight 1 2\nwidth 4\nmap\n....\n",
    "not octile": "type hex\nheight 1\nwidth 4\nmap\n....\n",
    "too few rows": "type octile\nheight 3\nwidth 4\nmap\n....\n....\n",
    "short row": "type octile\nheight 2\nwidth 4\nmap\n....\n...\n",
    "long row": "type octile\nheight 2\nwidth 4\nmap\n....\n.....\n",
    "unknown terrain": "type octile\nheight 2\nwidth 4\nmap\n....\n..x.\n",
    "empty file": "",
    "zero height": "type octile\nheight 0\nwidth 4\nmap\n",
    "zero width": "type octile\nheight 2\nwidth 0\nmap\n\n\n",
    "negative height": "type octile\nheight -2\nwidth 4\nmap\n....\n....\n",
}


@pytest.mark.parametrize("case", list(BAD_MAPS))
def test_malformed_map_names_the_file(tmp_path, case):
    p = write(tmp_path, "bad.map", BAD_MAPS[case])
    with pytest.raises(MovingAIFormatError, match=re.escape(str(p))):
        read_movingai_map(p)


BAD_SCENS = {
    "empty file": "",
    "no version line": SCEN.split("\n", 1)[1],
    "eight columns": "version 1\n3\tt.map\t4\t3\t1\t0\t3\t2\n",
    "ten columns": "version 1\n3\tt.map\t4\t3\t1\t0\t3\t2\t2.4\t9\n",
    "spaces not tabs": "version 1\n3 t.map 4 3 1 0 3 2 2.41421356\n",
    "non-numeric x": "version 1\n3\tt.map\t4\t3\tone\t0\t3\t2\t2.4\n",
    "non-numeric length": "version 1\n3\tt.map\t4\t3\t1\t0\t3\t2\tfar\n",
}


@pytest.mark.parametrize("case", list(BAD_SCENS))
def test_malformed_scen_names_the_file(tmp_path, case):
    p = write(tmp_path, "bad.scen", BAD_SCENS[case])
    with pytest.raises(MovingAIFormatError, match=re.escape(str(p))):
        read_scenarios(p)


def test_malformed_scen_names_the_line(tmp_path):
    p = write(tmp_path, "bad.scen", SCEN + "3\tt.map\t4\t3\t1\t0\t3\n")
    with pytest.raises(MovingAIFormatError, match=re.escape(f"{p}:3")):
        read_scenarios(p)


@pytest.mark.parametrize("reader", [read_movingai_map, read_scenarios])
def test_missing_file_names_the_file(tmp_path, reader):
    p = tmp_path / "missing.file"
    with pytest.raises(MovingAIFormatError, match=re.escape(str(p))):
        reader(p)


def test_movingai_format_error_is_a_value_error():
    assert issubclass(MovingAIFormatError, ValueError)


def test_planners_movingai_is_a_deprecated_alias():
    import warnings

    import warehouses
    from planners import movingai

    with pytest.warns(DeprecationWarning, match="warehouses.read_movingai_map"):
        assert movingai.read_map is warehouses.read_movingai_map
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(DeprecationWarning):
            movingai.Scenario  # noqa: B018
    with pytest.raises(AttributeError):
        movingai.nothing  # noqa: B018
