"""Independent cross-check of our modal analysis against OpenSees (through openseespy).

    python scenarios/validation/opensees_modal.py [--model arch|frame|deck|truss-arch]
        [--modes 20] [--offsets rigidLink|jntOffset] [--no-conventions]

The same :class:`~bridge_fem.model.FEModel` is built in OpenSees, both codes solve for the
lowest modes, and the modes are paired by the modal assurance criterion (MAC). The model
builder, the convention matching and the comparison are package code:
:mod:`bridge_fem.validation.opensees` (how the model is translated, which mass conventions
are matched and why) and :mod:`bridge_fem.validation.opensees_compare` (MAC pairing, the
differences left); this script is the command line over them.
"""
from __future__ import annotations

import argparse
import time

from bridge_fem.validation.examples import EXAMPLES, example
from bridge_fem.validation.opensees_compare import convention_effects, cross_check


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", choices=EXAMPLES, default="arch")
    parser.add_argument("--modes", type=int, default=20)
    parser.add_argument("--offsets", choices=("rigidLink", "jntOffset"), default="rigidLink")
    parser.add_argument("--no-conventions", action="store_true",
                        help="skip the table of convention effects (native vs matched)")
    args = parser.parse_args(argv)
    model, kwargs = example(args.model)
    print(f"model {args.model!r}: {model.n_dof} DOF, groups: "
          + ", ".join(f"{g.name} ({g.kind}, {g.n_elements})" for g in model.groups))
    print(f"OpenSees offsets: {args.offsets}; comparison on the convention-matched model\n")
    t0 = time.perf_counter()
    cross_check(model, args.modes, args.offsets, **kwargs)
    print(f"cross-check wall time {time.perf_counter() - t0:.2f} s")
    if not args.no_conventions:
        print("\nEffect of the matched mass conventions on OUR frequencies "
              "(torsion rho*J instead of rho*(Iy+Iz); then also no shell rotary inertia):")
        print(convention_effects(model, args.modes, **kwargs))


if __name__ == "__main__":
    main()
