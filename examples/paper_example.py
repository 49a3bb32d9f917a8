"""The paper's planar dive: plan it, prove it by simulation, draw Fig. 4 and Fig. 5(c).

Run: .venv/bin/python examples/paper_example.py [OUT_DIR]
"""

import math
import sys
from pathlib import Path

import somersault
from somersault.figures import plot_filmstrip, plot_phase_portrait

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
out.mkdir(parents=True, exist_ok=True)

body = somersault.Body.nam2003()
plan = somersault.plan(body, x0=(-0.5, 0.0, -math.pi / 2), target=(0.0, 0.0, 2.5 * math.pi),
                       u_max=4.0, momentum=70.0)
result = plan.simulate()  # the independent check: somersault.simulate(plan)
print(f"t1 = {plan.t1:.4f} s, t2 = {plan.t2:.4f} s, T = {plan.T:.4f} s ({plan.sequence})")
print(f"simulated final error: {abs(result.final_error).max():.1e} rad")

plot_phase_portrait(plan).figure.savefig(out / "example_fig4.png", dpi=100)
plot_filmstrip(plan, frames=8).figure.savefig(out / "example_fig5c.png", dpi=100)
print(f"wrote {out / 'example_fig4.png'} and {out / 'example_fig5c.png'}")
