"""How likely each spatial relation is, given the poses' uncertainty (uncertainty.md): the boxes
drawn from each uncertain object's distribution, the relations of docs/relations.md decided on
every draw by the function that decides them at the mean (:func:`relations._block`), counted.
A pair of certain objects gets 1 or 0, the stored answer's; the others a share of the draws.
"""

from __future__ import annotations

from pmk_cli.situation.layout import boxes
from pmk_cli.situation.relations import _COMPUTED, _block
from pmk_cli.situation.uncertain import decode, draws, generator
from pmk_cli.storage import terms as t
from pmk_cli.storage.protocol import Backend, winners
from pmk_cli.storage.reader import HAS_POSE

COVARIANCE = t.pmk("poseCovariance")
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


def centres(store: Backend, term: str, centre, samples: int, seed: int | None) -> list[tuple[float, float, float]] | None:
    """``samples`` draws of one object's centre about ``centre``, None for a certain pose."""
    cov = covariances(store).get(term)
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
    above 0, for ordered pairs of distinct boxes."""
    import numpy as np

    ids, iris, lo, hi, uncertain = sampled_boxes(store, samples, seed)
    pairs = [(i, j) for i in range(len(ids)) for j in range(len(ids)) if i != j]
    out: list[tuple[str, str, str, float]] = []
    for start in range(0, len(pairs), CHUNK):
        chunk = np.array(pairs[start:start + CHUNK]).reshape(-1, 2)
        a, b = chunk[:, 0], chunk[:, 1]
        # axis first (3, draws, pairs), as _block takes candidate pairs
        a_lo, a_hi = np.moveaxis(lo[:, a], 2, 0), np.moveaxis(hi[:, a], 2, 0)
        b_lo, b_hi = np.moveaxis(lo[:, b], 2, 0), np.moveaxis(hi[:, b], 2, 0)
        for name, holds in _block(a_lo, a_hi, b_lo, b_hi, eps, _COMPUTED):
            share = holds.mean(axis=0)
            for k in np.nonzero(share)[0].tolist():
                i, j = int(a[k]), int(b[k])
                out.append((iris[ids[i]], name, iris[ids[j]], float(share[k])))
    by_converse = {c: r for r, c in CONVERSE.items()}
    out += [(o, by_converse[r], s, p) for s, r, o, p in out if r in by_converse]
    return out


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
            a_lo, a_hi = np.moveaxis(lo[:, i], 1, 0), np.moveaxis(hi[:, i], 1, 0)
            b_lo, b_hi = np.moveaxis(lo[:, s], 1, 0), np.moveaxis(hi[:, s], 1, 0)
            on = next(holds for _name, holds in _block(a_lo, a_hi, b_lo, b_hi, eps, ("on",)))
            ox = np.minimum(hi[:, i, 0], rect.max_x) - np.maximum(lo[:, i, 0], rect.min_x)
            oy = np.minimum(hi[:, i, 1], rect.max_y) - np.maximum(lo[:, i, 1], rect.min_y)
            occupied |= on & (ox > eps) & (oy > eps)
        out[rect.id] = round(1.0 - float(occupied.mean()), 4)
    return out
