"""Rendering of the blade pair and the damper (matplotlib, off-screen)."""

from __future__ import annotations

import numpy as np

__all__ = ["draw_frame", "draw_frames", "HumanViewer", "RenderMixin"]

WIDTH, HEIGHT, DPI = 480, 360, 80
#: deflection exaggeration: a 5 mm tip amplitude is drawn as 0.15 m
EXAGGERATION = 30.0


def _blade_shape(sim, i: int, side: int):
    """(x, y) of a blade's axis in m, deflection exaggerated; root at y = 0."""
    m = sim.model_of(i)
    sc = m.scenario
    ne = sc.n_elements
    off = side * 2 * ne
    w = np.concatenate([[0.0], sim.states[i, off : off + 2 * ne : 2]])
    y = np.linspace(0.0, sc.beam.length, ne + 1)
    return w * EXAGGERATION, y


def draw_frame(sim, i: int) -> np.ndarray:
    """RGB frame (HEIGHT, WIDTH, 3) uint8 of env ``i``: blades, damper and radial load."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from ..physics.state import contact_forces

    fig = Figure(figsize=(WIDTH / DPI, HEIGHT / DPI), dpi=DPI)
    FigureCanvasAgg(fig)
    ax = fig.add_axes([0.0, 0.0, 1.0, 0.92])
    sc = sim.model.scenario
    pitch = 0.25
    yp = sc.damper.platform_position
    for side, x0, col in ((0, -pitch, "tab:blue"), (1, pitch, "tab:orange")):
        w, y = _blade_shape(sim, i, side)
        ax.plot(x0 + w, y, color=col, lw=4, solid_capstyle="round")
        j = sc.platform_node
        ax.plot([x0 + w[j] - 0.06, x0 + w[j] + 0.06], [yp, yp], color=col, lw=3)
    normal, friction, _ = contact_forces(sim.model_of(i), sim.states[i : i + 1])
    n = sim.model.n_dof
    ud, vd = sim.states[i, n - 2] * EXAGGERATION, sim.states[i, n - 1] * EXAGGERATION
    wedge = np.array([[-0.08, 0.0], [0.0, 0.05], [0.08, 0.0], [-0.08, 0.0]])
    ax.fill(wedge[:, 0] + ud, wedge[:, 1] + yp - 0.06 + vd, color="0.3")
    load = sim.total_load()[i]
    ln = 0.25 * load / sim.max_load
    ax.annotate("", xy=(ud, yp - 0.065), xytext=(ud, yp - 0.065 - max(ln, 1e-3)),
                arrowprops={"arrowstyle": "->", "color": "tab:red", "lw": 2})
    t = sim.states[i, sim.model.layout.time]
    fig.suptitle(
        f"t={t:.3f} s  f={sim.frequency[i]:.2f} Hz  load={load / 1e3:.1f} kN  "
        f"N=({normal[0, 0] / 1e3:.1f}, {normal[0, 1] / 1e3:.1f}) kN",
        fontsize=9,
    )
    ax.set_xlim(-0.6, 0.6)
    ax.set_ylim(-0.25, sc.beam.length + 0.1)
    ax.set_aspect("equal")
    ax.axhline(0.0, color="k", lw=2)
    ax.axis("off")
    fig.canvas.draw()
    buf = np.asarray(fig.canvas.buffer_rgba())
    return np.ascontiguousarray(buf[:, :, :3])


def draw_frames(sim, indices) -> list[np.ndarray]:
    """``draw_frame`` of each env in ``indices``."""
    return [draw_frame(sim, i) for i in indices]


class HumanViewer:
    """Shows frames in a matplotlib window (needs an interactive backend)."""

    def __init__(self):
        import matplotlib.pyplot as plt

        self._plt = plt
        self._fig, self._ax = plt.subplots(figsize=(WIDTH / DPI, HEIGHT / DPI), dpi=DPI)
        self._ax.axis("off")
        self._im = None

    def show(self, frame: np.ndarray) -> None:
        if self._im is None:
            self._im = self._ax.imshow(frame)
        else:
            self._im.set_data(frame)
        self._fig.canvas.draw_idle()
        self._plt.pause(0.001)

    def close(self) -> None:
        self._plt.close(self._fig)


class RenderMixin:
    """``render()`` and ``close()`` of an env that holds a ``DamperSim`` in ``self.sim`` (drawn
    for sub-env 0), a ``render_mode`` and a ``_renderer`` (None until a human window opens)."""

    def render(self):
        if self.render_mode is None:
            import gymnasium as gym

            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        frame = draw_frame(self.sim, 0)
        if self.render_mode == "rgb_array":
            return frame
        if self._renderer is None:
            self._renderer = HumanViewer()
        self._renderer.show(frame)
        return None

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
