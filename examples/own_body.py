"""Your own body and postures: a lighter robot, a tuck-to-layout target, both momentum signs.

Run: .venv/bin/python examples/own_body.py [OUT_DIR]
"""

import math
import sys
from pathlib import Path

import somersault
from somersault.figures import plot_inputs, plot_states

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
out.mkdir(parents=True, exist_ok=True)

robot = somersault.Body(M=8.0, m1=1.5, m2=2.5, l1=0.25, l2=0.35, r=0.1, J=0.08, J1=0.01, J2=0.02)
x0 = (1.2, 0.8, 0.0)                      # tucked at take-off
for momentum in (6.0, -6.0):
    turn = math.copysign(2 * math.pi, momentum)   # one somersault along the momentum
    plan = somersault.plan(robot, x0, (0.0, 0.0, turn), u_max=6.0, momentum=momentum,
                           modulo_2pi=True)
    result = somersault.simulate(robot, x0, plan, momentum=momentum)
    print(f"P0 = {momentum:+.0f}: {plan.sequence}, region {plan.region}, T = {plan.T:.3f} s, "
          f"{plan.turns:+d} turns, final error {abs(result.final_error).max():.1e} rad")
    tag = "positive" if momentum > 0 else "negative"
    switches = plan.switching_times
    plot_states(result, switching_times=switches).figure.savefig(out / f"robot_{tag}_states.png")
    plot_inputs(result, switching_times=switches).figure.savefig(out / f"robot_{tag}_inputs.png")
