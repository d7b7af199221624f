"""Where a map entry goes on a flat image: nested 2-D grids for a multi-dimensional grid.

A D-dimensional grid with n cells per dimension is drawn as in Fig. 4 of Cully et al. (2015):
even dimensions (0, 2, 4, ...) go along x, odd ones (1, 3, 5, ...) along y, the first pair being
the outermost grid. For the hexapod's 6-D duty-factor map (5 cells each) the image is 125 x 125:
dimensions 0/1 pick one of 5 x 5 large blocks, 2/3 one of 5 x 5 blocks inside it, 4/5 the cell.
"""
import numpy as np


def image_shape(cells_per_dim):
    xs = cells_per_dim[0::2]
    ys = cells_per_dim[1::2] or [1]
    return int(np.prod(ys)), int(np.prod(xs))  # rows, columns


def flat_xy(coords, cells_per_dim):
    """coords: (N, D) integer grid coordinates -> (x, y) integer arrays."""
    coords = np.asarray(coords, dtype=np.int64)
    x = np.zeros(len(coords), dtype=np.int64)
    y = np.zeros(len(coords), dtype=np.int64)
    for d, n in enumerate(cells_per_dim):
        if d % 2 == 0:
            x = x * n + coords[:, d]
        else:
            y = y * n + coords[:, d]
    return x, y


def image(coords, values, cells_per_dim):
    """A 2-D array with NaN for empty cells."""
    rows, cols = image_shape(cells_per_dim)
    img = np.full((rows, cols), np.nan)
    x, y = flat_xy(coords, cells_per_dim)
    img[y, x] = values
    return img


def draw_block_lines(ax, cells_per_dim, color="0.35", levels=None):
    """Lines between the nested blocks (thicker for the outer ones); `levels` limits how many
    nesting levels get lines (None: all)."""
    rows, cols = image_shape(cells_per_dim)
    for axis_dims, limit, horizontal in ((cells_per_dim[0::2], cols, False),
                                         (cells_per_dim[1::2], rows, True)):
        if len(axis_dims) < 2:
            continue
        span = limit
        for level, n in enumerate(axis_dims[:-1]):
            span //= n
            if levels is not None and level >= levels:
                break
            width = 1.6 / (level + 1)
            for k in range(1, limit // span):
                pos = k * span - 0.5
                if horizontal:
                    ax.axhline(pos, color=color, lw=width)
                else:
                    ax.axvline(pos, color=color, lw=width)


def axis_labels(ax, num_dims, robot):
    if robot == "hexapod" and num_dims == 6:
        ax.set_xlabel("duty factor of legs 0 (outer blocks), 2 (middle), 4 (cells)")
        ax.set_ylabel("duty factor of legs 1 (outer blocks), 3 (middle), 5 (cells)")
    elif num_dims == 2:
        ax.set_xlabel("descriptor 0 (cell)")
        ax.set_ylabel("descriptor 1 (cell)")
    else:
        ax.set_xlabel("descriptors " + ", ".join(str(d) for d in range(0, num_dims, 2)))
        ax.set_ylabel("descriptors " + ", ".join(str(d) for d in range(1, num_dims, 2)))


def outer_ticks(ax, cells_per_dim, x_labels, y_labels):
    """Ticks at the centres of the outermost blocks, labelled with their bin centres."""
    rows, cols = image_shape(cells_per_dim)
    if x_labels:
        span = cols // cells_per_dim[0]
        ax.set_xticks([span * (k + 0.5) - 0.5 for k in range(cells_per_dim[0])])
        ax.set_xticklabels(x_labels)
    if y_labels and len(cells_per_dim) > 1:
        span = rows // cells_per_dim[1]
        ax.set_yticks([span * (k + 0.5) - 0.5 for k in range(cells_per_dim[1])])
        ax.set_yticklabels(y_labels)
