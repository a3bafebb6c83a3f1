"""Long calls release the GIL: another Python thread keeps running during them."""

import threading
import time

import tomslam


def test_solve_releases_the_gil():
    done = threading.Event()
    took = []

    def work():
        t0 = time.perf_counter()
        tomslam.solve(n_p=2000)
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
    # Holding the GIL, the solve would stall this loop for its whole duration (about a
    # second); released, the loop ticks on throughout.
    assert took[0] > 0.2
    assert max(gaps) < 0.5 * took[0], (max(gaps), took[0])
    assert len(ticks) > 10
