"""A landmark initializer that is slow (``delay`` seconds per pair) and fails on the pairs in ``fail_pairs``,
for tests that cancel a running job or need a pair to fail (``init._target_=flaky_init.FlakyInit``, with
this folder on PYTHONPATH)."""

import time
from dataclasses import dataclass

from elastic_bench.methods.init import LandmarkInit


@dataclass(frozen=True)
class FlakyInit(LandmarkInit):
    delay: float = 0.0
    fail_pairs: tuple = ()

    def __call__(self, pair, basis1, basis2):
        time.sleep(self.delay)
        if pair.name in self.fail_pairs:
            raise RuntimeError(f"injected failure on {pair.name}")
        return super().__call__(pair, basis1, basis2)
