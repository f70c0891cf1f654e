"""How likely each spatial relation is, given the poses' uncertainty (uncertainty.md): the boxes
drawn from each uncertain object's distribution, the relations of docs/relations.md decided on
every draw by the function that decides them at the mean (:func:`relations._block`), counted.
A pair of certain objects gets 1 or 0, the stored answer's; the others a share of the draws.
"""

from __future__ import annotations

from pmk_cli.situation.layout import boxes
from pmk_cli.situation.relations import _COMPUTED, _block, holds_over
from pmk_cli.situation.uncertain import COVARIANCE, decode, draws, generator
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import Backend, winners
from pmk_cli.storage.reader import HAS_POSE

CONVERSE = {"right": "left", "below": "above", "contains": "inside", "in_front_of": "behind"}  # r(A,B) is c(B,A)
CHUNK = 256  # pairs per block: draws x pairs x 3 doubles stay small


def covariances(store: Backend) -> dict[str, tuple[float, ...]]:
    """Object IRI -> its pose's stored covariance (the uncertain objects)."""
    rows = store.predicate_rows([COVARIANCE])
    if not rows:
        return {}
    by_node = winners((g, s, o) for g, s, _p, o in rows)
    poses = winners((g, s, o) for g, s, _p, o in store.predicate_rows([HAS_POSE]))
    out = {}
    for x, node in poses.items():
        cov = decode(str(t.value(by_node[node]))) if node in by_node else None
        if cov is not None:
            out[x] = cov
    return out


def centres(cov: tuple[float, ...] | None, centre, samples: int, seed: int | None) -> list[tuple[float, float, float]] | None:
    """``samples`` draws of one object's centre about ``centre`` (its pose's covariance ``cov``,
    from :func:`covariances`), None for a certain pose."""
    if cov is None:
        return None
    positions, _quats = draws(centre, (0.0, 0.0, 0.0, 1.0), cov, samples, generator(seed))
    return [tuple(p) for p in positions.tolist()]  # type: ignore[misc]


def sampled_boxes(store: Backend, samples: int, seed: int | None):
    """(ids, iris, lo, hi, uncertain): each box's AABB per draw, arrays (samples, boxes, 3); a
    certain box the same in every draw."""
    import numpy as np

    from pmk_cli.situation.relations import _matrices

    iris: dict[str, str] = {}
    found = boxes(store, iris)
    cov = covariances(store)
    rng = generator(seed)
    n, b = samples, len(found)
    centres = np.empty((n, b, 3))
    quats = np.empty((n, b, 4))
    uncertain = set()
    for k, box in enumerate(found):  # in box order: the same draws for the same KB and seed
        c = cov.get(iris[box.id])
        if c is None:
            centres[:, k], quats[:, k] = box.center, box.orientation
        else:
            uncertain.add(k)
            centres[:, k], quats[:, k] = draws(box.center, box.orientation, c, n, rng)
    sizes = np.array([box.size for box in found], dtype=float).reshape(1, b, 3)
    half = (np.abs(_matrices(quats.reshape(-1, 4))) @ (np.broadcast_to(sizes, (n, b, 3)).reshape(-1, 3) / 2)[..., None])[..., 0]
    half = half.reshape(n, b, 3)
    return [box.id for box in found], iris, centres - half, centres + half, uncertain


def probabilities(store: Backend, eps: float, samples: int, seed: int | None) -> list[tuple[str, str, str, float]]:
    """(subject IRI, relation, object IRI, probability) of every relation with a probability
    above 0, for ordered pairs of distinct boxes. A pair whose every relation is decided by the
    boxes' envelopes over all draws (always or never, as for two far apart or two certain
    boxes) is not drawn pair by pair: the answer is the same, at a fraction of the work."""
    import numpy as np

    ids, iris, lo, hi, _uncertain = sampled_boxes(store, samples, seed)
    n = len(ids)
    ii, jj = np.nonzero(~np.eye(n, dtype=bool))
    decided, sure = _decided(lo, hi, ii, jj, eps)
    out: list[tuple[str, str, str, float]] = []
    for name, always in sure.items():
        for k in np.nonzero(always & decided)[0].tolist():
            out.append((iris[ids[int(ii[k])]], name, iris[ids[int(jj[k])]], 1.0))
    todo = np.nonzero(~decided)[0]
    for start in range(0, len(todo), CHUNK):
        rows = todo[start:start + CHUNK]
        a, b = ii[rows], jj[rows]
        # axis first (3, draws, pairs), as _block takes candidate pairs
        a_lo, a_hi = np.moveaxis(lo[:, a], 2, 0), np.moveaxis(hi[:, a], 2, 0)
        b_lo, b_hi = np.moveaxis(lo[:, b], 2, 0), np.moveaxis(hi[:, b], 2, 0)
        for name, holds in _block(a_lo, a_hi, b_lo, b_hi, eps, _COMPUTED):
            share = holds.mean(axis=0)
            for k in np.nonzero(share)[0].tolist():
                out.append((iris[ids[int(a[k])]], name, iris[ids[int(b[k])]], float(share[k])))
    # on: less the draws where the subject rests in a container over the object (relations._resting)
    at = {iris[x]: k for k, x in enumerate(ids)}
    out = [(s, r, o, float(on_draws(lo, hi, at[s], at[o], eps).mean()) if r == "on" else p) for s, r, o, p in out]
    out = [row for row in out if row[3] > 0]
    by_converse = {c: r for r, c in CONVERSE.items()}
    out += [(o, by_converse[r], s, p) for s, r, o, p in out if r in by_converse]
    return out


def on_draws(lo, hi, a: int, b: int, eps: float):
    """Per draw (lo, hi: (draws, boxes, 3)): whether box a is on box b (relations.md, with
    relations._resting's rule: not when a third box that holds a is on b)."""
    import numpy as np

    def axis_first(x, rows):
        return np.moveaxis(x[:, rows], -1, 0)

    on = next(h for _n, h in _block(axis_first(lo, a), axis_first(hi, a), axis_first(lo, b), axis_first(hi, b), eps, ("on",)))
    if not on.any():
        return on
    # containers: the boxes whose envelope over the draws meets a's (x and y), with a bottom
    # that may lie below a's by at most 2 eps (a and it both touching b's top)
    lo_min, lo_max, hi_max = lo.min(0), lo.max(0), hi.max(0)
    near = (lo_min[:, 0] <= hi_max[a, 0] + eps) & (hi_max[:, 0] >= lo_min[a, 0] - eps) & \
        (lo_min[:, 1] <= hi_max[a, 1] + eps) & (hi_max[:, 1] >= lo_min[a, 1] - eps) & \
        (lo_min[:, 2] < lo_max[a, 2]) & (lo_min[a, 2] - lo_max[:, 2] <= 2 * eps)
    near[[a, b]] = False
    c = np.nonzero(near)[0]
    if not len(c):
        return on
    a_lo, a_hi = (np.moveaxis(np.broadcast_to(x[:, [a]], (len(x), len(c), 3)), -1, 0) for x in (lo, hi))
    b_lo, b_hi = (np.moveaxis(np.broadcast_to(x[:, [b]], (len(x), len(c), 3)), -1, 0) for x in (lo, hi))
    c_lo, c_hi = axis_first(lo, c), axis_first(hi, c)
    return on & ~holds_over(a_lo, a_hi, c_lo, c_hi, b_lo, b_hi, eps).any(axis=1)


def _decided(lo, hi, ii, jj, eps: float):
    """Per ordered pair: whether every computed relation is the same in every draw, and which
    hold always. Each axis test of relations.md is bounded by the two boxes' envelopes (the
    least and greatest of each face over the draws): always where its lower bound passes,
    never where its upper bound fails."""
    import numpy as np

    lo_min, lo_max, hi_min, hi_max = lo.min(0), lo.max(0), hi.min(0), hi.max(0)
    al, ah, bl, bh = (lo_min[ii], lo_max[ii]), (hi_min[ii], hi_max[ii]), (lo_min[jj], lo_max[jj]), (hi_min[jj], hi_max[jj])

    def at_least(low, high, bound):  # (always, never) of "x >= bound" for x in [low, high]
        return low >= bound, high < bound

    def within(k):  # a_lo >= b_lo - eps and a_hi <= b_hi + eps
        t1 = at_least(al[0][:, k] - bl[1][:, k], al[1][:, k] - bl[0][:, k], -eps)
        t2 = at_least(bh[0][:, k] - ah[1][:, k], bh[1][:, k] - ah[0][:, k], -eps)
        return t1[0] & t2[0], t1[1] | t2[1]

    def overlap(k):  # min(a_hi, b_hi) - max(a_lo, b_lo) > eps
        low = np.minimum(ah[0][:, k], bh[0][:, k]) - np.maximum(al[1][:, k], bl[1][:, k])
        high = np.minimum(ah[1][:, k], bh[1][:, k]) - np.maximum(al[0][:, k], bl[0][:, k])
        return low > eps, high <= eps

    def beyond(k):  # a_lo >= b_hi - eps
        return at_least(al[0][:, k] - bh[1][:, k], al[1][:, k] - bh[0][:, k], -eps)

    def contiguous():  # |a_lo_z - b_hi_z| <= eps
        low, high = al[0][:, 2] - bh[1][:, 2], al[1][:, 2] - bh[0][:, 2]
        return (low >= -eps) & (high <= eps), (low > eps) | (high < -eps)

    def both(*tests):
        return np.logical_and.reduce([x[0] for x in tests]), np.logical_or.reduce([x[1] for x in tests])

    on = both(within(0), within(1), contiguous())
    above_off = both(overlap(0), overlap(1), beyond(2))
    relations = {"on": on, "inside": both(within(0), within(1), overlap(2)), "left": both(overlap(0), overlap(2), beyond(1)),
                 "above": (on[0] | above_off[0], on[1] & above_off[1]), "behind": both(overlap(1), overlap(2), beyond(0))}
    decided = np.logical_and.reduce([always | never for always, never in relations.values()])
    return decided, {name: always for name, (always, _never) in relations.items()}


def free_chances(store: Backend, exclude: str, eps: float, samples: int, seed: int | None) -> dict[str, float]:
    """Each placement region's chance of being free (relations.md's occupancy on every draw: no
    object but ``exclude`` on its surface with its footprint over the rectangle by more than
    eps on x and y), keyed by the region's local name."""
    import numpy as np

    from pmk_cli.situation.layout import rects

    ids, _iris, lo, hi, _uncertain = sampled_boxes(store, samples, seed)
    index = {b: k for k, b in enumerate(ids)}
    out = {}
    for rect in rects(store):
        s = index.get(rect.surface)
        if s is None:
            continue
        occupied = np.zeros(samples, dtype=bool)
        for i, name in enumerate(ids):
            if i == s or name == exclude:
                continue
            on = on_draws(lo, hi, i, s, eps)
            ox = np.minimum(hi[:, i, 0], rect.max_x) - np.maximum(lo[:, i, 0], rect.min_x)
            oy = np.minimum(hi[:, i, 1], rect.max_y) - np.maximum(lo[:, i, 1], rect.min_y)
            occupied |= on & (ox > eps) & (oy > eps)
        out[rect.id] = round(1.0 - float(occupied.mean()), 4)
    return out
