"""Page 1 of the app: the paper's finger, the explorer of notebook 08, and a finger with two branches."""

from __future__ import annotations


def paper_page():
    """Page 1: the explorer of notebook 08 on the paper's data (M2, calibrated on Tables 4-7), and in a second tab
    the example sweep's finger (synthetic), whose model has two branches and a branch toggle (made when the tab is
    first opened)."""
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
    later = w.VBox([w.HTML("<p>Fitting the filmed finger's two branches…</p>")])
    tabs = w.Tab([explorer.widget().add_class("dak-finger-paper"), later])
    tabs.set_title(0, "the paper's finger (M2)")
    tabs.set_title(1, "a filmed sweep: two branches (synthetic)")

    def open_sweep(change: dict) -> None:
        """The second tab's explorer is made when the tab is first opened: the first tab shows sooner, and a
        class that opens the page together does not fit the sweep in every kernel."""
        if change["new"] == 1 and "dak-finger-sweep" not in later.children[0]._dom_classes:
            later.children = (sweep_explorer().widget().add_class("dak-finger-sweep"),)

    tabs.observe(open_sweep, names="selected_index")
    return w.VBox([intro, tabs])
