"""The text map format: reading, writing, and refusing bad files."""

from __future__ import annotations

import numpy as np
import pytest

from gridcover import OBSTACLE, OUTSIDE, MapFormatError, read_text, write_text
from gridcover.io.text import parse_text


def test_reads_every_kind_of_cell():
    g = parse_text(b"; a comment\r\n.S#?\r\n....\r\n\r\n")
    assert g.shape == (2, 4)
    assert g.start == (0, 1)
    assert g.cells[0, 2] == OBSTACLE and g.cells[0, 3] == OUTSIDE
    assert g.free_count == 6


def test_round_trip(tmp_path):
    cells = np.array([[0, 1, 2], [0, 0, 1]], np.uint8)
    from gridcover import Grid

    p = tmp_path / "m.txt"
    write_text(Grid(cells), p, start=(1, 0))
    g = read_text(p)
    assert np.array_equal(g.cells, cells) and g.start == (1, 0)


@pytest.mark.parametrize(
    ("data", "words"),
    [
        (b"", "empty"),
        (b"\n\n  \n", "empty"),
        (b"...\n..\n...\n", "not rectangular: row 2 has 2"),
        (b"..x\n...\n", "unknown character 'x' at row 1, column 3"),
        (b"\x00\x01\x02\xff", "binary"),
        (b".\xff.\n...\n", "byte 0xff"),
        (b"S.\n.S\n", "2 start cells"),
    ],
)
def test_bad_maps_name_the_problem(data, words):
    with pytest.raises(MapFormatError, match=words.replace("(", r"\(")):
        parse_text(data, name="bad.txt")


def test_missing_file_is_a_map_error(tmp_path):
    with pytest.raises(MapFormatError, match="cannot read"):
        read_text(tmp_path / "nope.txt")
