"""The grounding stays out of the planning path's imports."""
import subprocess
import sys


def test_importing_ocplan_and_the_grounding_commands_loads_no_numerics():
    code = (
        "import sys, ocplan, ocplan.grounding, ocplan.grounding.commands, ocplan.grounding.relations\n"
        "heavy = [m for m in ('numpy', 'scipy', 'pybullet', 'matplotlib') if m in sys.modules]\n"
        "print(','.join(heavy))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
