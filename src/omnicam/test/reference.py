"""Small, obviously-correct numpy references for the C++ kernels and the
pipeline elements.  Slow on purpose: loops over shifts and circle samples,
np.roll for rotations, no cleverness."""

import numpy as np


def idf(a, b, name):
    a = a.astype(np.float64)
    b = b.astype(np.float64)
    if name == "ssd":
        return np.mean((a - b) ** 2)
    if name == "sad":
        return np.mean(np.abs(a - b))
    if name == "pld":
        return 100.0 * np.mean(a != b)
    raise ValueError(name)


def shift(image, delta):
    """shift(I, delta)[:, j] = I[:, (j + delta) % W] (eq. 2.5)."""
    return np.roll(image, -delta, axis=1)


def curve(a, b, name):
    return np.array([idf(a, shift(b, d), name) for d in range(a.shape[1])])


def compare(a, b, name):
    c = curve(a, b, name)
    s = int(np.argmin(c))
    return s, c[s]


def localize(query, memory, name):
    res = [compare(query, m, name) for m in memory]
    return np.array([d for _, d in res]), np.array([s for s, _ in res])


def _transitions(pattern, points):
    bits = [(pattern >> p) & 1 for p in range(points)]
    return sum(bits[p] != bits[(p + 1) % points] for p in range(points))


def lbp_label(pattern, points, kind):
    if kind == "default":
        return pattern
    if kind == "ri":
        rot = [((pattern >> i) | (pattern << (points - i))) & ((1 << points) - 1) for i in range(points)]
        return min(rot)
    uniform = _transitions(pattern, points) <= 2
    if kind == "u2":
        return pattern if uniform else 1 << points
    if kind == "riu2":
        return bin(pattern).count("1") if uniform else points + 1
    raise ValueError(kind)


def lbp(image, points, radius, kind):
    """LBP with wrapped columns and edge-clamped rows (omnicam.lbp's contract)."""
    img = image.astype(np.float64)
    h, w = img.shape
    rows = np.arange(h)[:, None]
    cols = np.arange(w)[None, :]
    code = np.zeros((h, w), dtype=np.int64)
    for p in range(points):
        dr = np.round(-radius * np.sin(2 * np.pi * p / points), 5)
        dc = np.round(radius * np.cos(2 * np.pi * p / points), 5)
        r = rows + dr
        c = cols + dc
        r0, r1 = np.floor(r), np.ceil(r)
        c0, c1 = np.floor(c), np.ceil(c)
        fr, fc = r - r0, c - c0
        r0 = np.clip(r0, 0, h - 1).astype(int)
        r1 = np.clip(r1, 0, h - 1).astype(int)
        c0 = c0.astype(int) % w
        c1 = c1.astype(int) % w
        top = (1 - fc) * img[r0, c0] + fc * img[r0, c1]
        bottom = (1 - fc) * img[r1, c0] + fc * img[r1, c1]
        v = (1 - fr) * top + fr * bottom
        code |= (v - img >= 0).astype(np.int64) << p
    table = np.array([lbp_label(x, points, kind) for x in range(1 << points)])
    return table[code]


def pchl(labels, n_labels, regions, width):
    """Column histograms of labels (4.3.2): (n_labels * regions, W) counts."""
    h, w = labels.shape
    out = np.zeros((n_labels * regions, w))
    bounds = [(r * h) // regions for r in range(regions + 1)]
    for j in range(w):
        cols = [(j - width // 2 + k) % w for k in range(width)]
        for r in range(regions):
            block = labels[bounds[r]:bounds[r + 1]][:, cols]
            out[r * n_labels:(r + 1) * n_labels, j] = np.bincount(block.ravel(), minlength=n_labels)[:n_labels]
    return out


def remap_bilinear(image, mx, my):
    """Bilinear sampling, 0 outside the image and where the maps are NaN."""
    img = image.astype(np.float64)
    h, w = img.shape
    padded = np.zeros((h + 2, w + 2))
    padded[1:-1, 1:-1] = img
    ok = np.isfinite(mx) & np.isfinite(my) & (mx > -1) & (my > -1) & (mx < w) & (my < h)
    x = np.where(ok, mx, 0).astype(np.float64)
    y = np.where(ok, my, 0).astype(np.float64)
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = x - x0, y - y0
    xi, yi = x0.astype(int) + 1, y0.astype(int) + 1
    v = ((1 - fx) * (1 - fy) * padded[yi, xi] + fx * (1 - fy) * padded[yi, xi + 1]
         + (1 - fx) * fy * padded[yi + 1, xi] + fx * fy * padded[yi + 1, xi + 1])
    return np.where(ok, v, 0)
