"""EulerExplorer: Euler's formula for the radial curvature, with an angle slider."""

from __future__ import annotations

import io
import math

import ipywidgets as W


class EulerExplorer(W.VBox):
    """Euler's formula ``k_r = k1 cos²φ + k2 sin²φ`` with an angle slider.

    Shows the curve ``k_r(φ)`` for the given principal curvatures, a marker at
    the slider's angle and the value in a label.  ``explorer.phi`` is the
    slider (degrees), ``explorer.kr`` the current value.
    """

    def __init__(self, k1=1.0, k2=-0.5, phi=30.0):
        self.k1, self.k2 = float(k1), float(k2)
        self.phi = W.FloatSlider(value=float(phi), min=0.0, max=180.0, step=1.0,
                                 description="φ (deg)", continuous_update=True)
        self.label = W.Label()
        self.plot = W.Image(format="png")
        self.phi.observe(self._update, names="value")
        super().__init__([self.phi, self.label, self.plot])
        self._update()

    @property
    def kr(self) -> float:
        from ..teaching import euler_kr

        return float(euler_kr(self.k1, self.k2, math.radians(self.phi.value)))

    def _update(self, change=None):
        from ..teaching import plot_euler

        self.label.value = (f"k1 = {self.k1:+.3f}, k2 = {self.k2:+.3f}, φ = {self.phi.value:.0f}° "
                            f"→ k_r = {self.kr:+.4f}")
        fig = plot_euler(self.k1, self.k2, phi_deg=self.phi.value)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=80)
        import matplotlib.pyplot as plt

        plt.close(fig)
        self.plot.value = buf.getvalue()
