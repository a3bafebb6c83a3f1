"""Long calls release the GIL: another Python thread keeps running during them."""

import threading
import time

import tomslam


def test_solve_releases_the_gil():
    done = threading.Event()
    took = []

    def work():
        # Several solves, so that the check below does not depend on how fast one is.
        for _ in range(3):
            t0 = time.perf_counter()
            tomslam.solve(n_p=4000)
            took.append(time.perf_counter() - t0)
        done.set()

    worker = threading.Thread(target=work)
    ticks = [time.perf_counter()]
    worker.start()
    while not done.is_set():
        time.sleep(0.001)
        ticks.append(time.perf_counter())
    worker.join()
    gaps = [b - a for a, b in zip(ticks, ticks[1:])]
    # Holding the GIL, each solve would stall this loop for its whole duration; released,
    # the loop ticks on throughout, far more often than once per solve.
    assert max(gaps) < 0.5 * min(took), (max(gaps), took)
    assert len(ticks) > 10 * len(took)
