"""``scaled``: the desired profile slowed uniformly in time, the plain velocity-scaling baseline.

Playing s_d(t) at s_d(t / k) divides every speed by k and every path acceleration by k^2, so
b = sdot^2 becomes b / k^2 and every joint velocity scales with 1/k, every joint acceleration
(q' sddot + q'' sdot^2) with 1/k^2. The smallest k >= 1 that fits is therefore

    k = max(1, max |qd| / v_max, sqrt(max |qdd| / a_max))

over the whole motion, nodes and between them (``usage.dense_usage``, exact), and rest
times at the nodes last k times longer. The desired motion starts and ends at rest, so nothing
else (no speed step at an end, no control period) enters k.
"""

from __future__ import annotations

import math

from gesto.planning.retiming.usage import DenseUsage


def time_scale(usage: DenseUsage) -> float:
    """The slow-down factor k >= 1 for a profile whose limit use is ``usage``."""
    return max(1.0, float(usage.velocity.max()), math.sqrt(float(usage.acceleration.max())))
