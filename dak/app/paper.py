"""Page 1 of the app: the paper's finger, the explorer of notebook 08, and a finger with two branches."""

from __future__ import annotations


def paper_page():
    """Page 1: the explorer of notebook 08 on the paper's data (M2, calibrated on Tables 4-7), and in a second tab
    the example sweep's finger (synthetic), whose model has two branches and a branch toggle."""
    import ipywidgets as w

    from dak.viz.style import use_style
    from dak.workflows.exploring import paper_explorer, sweep_explorer

    use_style()
    explorer = paper_explorer()
    intro = w.HTML(
        "<h2>The paper's finger</h2><p>Drag the pressure (or type it into the box beside the slider): the finger is "
        "redrawn from the DAK model M2 and the table reads out the absolute angles φ, the relative angles q and the "
        "opening of a two-finger gripper. Enter a target opening to get the pressure to apply. The paper photographed "
        "its finger once at each pressure, so its model has one curve per angle; the second tab shows a finger "
        "filmed through whole cycles, whose model has an inflation and a deflation branch.</p>"
    )
    tabs = w.Tab(
        [explorer.widget().add_class("dak-finger-paper"), sweep_explorer().widget().add_class("dak-finger-sweep")]
    )
    tabs.set_title(0, "the paper's finger (M2)")
    tabs.set_title(1, "a filmed sweep: two branches (synthetic)")
    return w.VBox([intro, tabs])
