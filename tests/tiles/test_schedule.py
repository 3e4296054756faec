import warnings

from sketch2scene.tiles import schedule


def test_a_second_local_cluster_takes_a_free_port_quietly():
    # Two builds at once: the second scheduler's HTTP server must not fall back from a
    # taken port with a UserWarning (a free port is asked for from the start).
    first = schedule.connect(1)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            second = schedule.connect(1)
            try:
                assert second.n_workers() == 1
            finally:
                second.close()
    finally:
        first.close()
    assert [str(w.message) for w in caught if "already in use" in str(w.message)] == []
