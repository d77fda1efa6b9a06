"""Chart labels: each moved, when it would cover an earlier one, to a free place nearby."""


def test_labels_of_points_close_together_do_not_cover_each_other():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from globalchart.charts import _declutter

    fig, ax = plt.subplots(figsize=(4, 3))
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 10)
    for k in range(4):  # four labels on points 0.1 apart: drawn where they are, they pile up
        ax.annotate(f"label number {k}", (5 + 0.1 * k, 5), xytext=(4, 3), textcoords="offset points", fontsize=8)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    before = [t.get_window_extent(renderer) for t in ax.texts]
    assert any(a.overlaps(b) for i, a in enumerate(before) for b in before[i + 1:])
    _declutter(ax)
    after = [t.get_window_extent(renderer) for t in ax.texts]
    assert not any(a.overlaps(b) for i, a in enumerate(after) for b in after[i + 1:])
    plt.close(fig)


def test_labels_with_no_free_place_cover_as_little_as_they_can():
    # the fit's Euler chart: three reports on one cluster among the reference mosaics' own labels;
    # no offset was free, so each kept its first place, on top of the others
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from globalchart.charts import _declutter

    fig, ax = plt.subplots(figsize=(4, 3))
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 10)
    for y in range(0, 11):      # a wall of small labels all around the cluster
        for x in range(0, 10, 2):
            ax.annotate("ref", (x, y), xytext=(0, 0), textcoords="offset points", fontsize=7)
    names = ["field data", "cut model (fitted)", "break model (fitted)"]
    for k, name in enumerate(names):
        ax.annotate(name, (5 + 0.05 * k, 5), xytext=(6, 6), textcoords="offset points", fontsize=8)
    fig.canvas.draw()
    _declutter(ax)
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in ax.texts if t.get_text() in names]
    assert not any(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1:])
    plt.close(fig)
