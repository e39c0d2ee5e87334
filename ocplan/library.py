"""The shipped domains library (``domains/``): where it is and what is in it.

In a checkout (or an editable install) it is the ``domains/`` folder beside the
package; a regular install puts it in ``<prefix>/share/ocplan/domains``
(``[options.data_files]`` in setup.cfg).
"""
from __future__ import annotations

import sys
TYPE_CHECKING = False  # not from typing: 4.5 ms at start-up

if TYPE_CHECKING:
    from pathlib import Path


# pathlib is imported when the library is looked at, not at start-up: a
# solve with the domain beside the problem never needs it (~3 ms).

def shipped_domains_dir() -> Path | None:
    from pathlib import Path

    here = Path(__file__).resolve().parent
    for candidate in (here.parent / "domains", Path(sys.prefix) / "share" / "ocplan" / "domains"):
        if candidate.is_dir():
            return candidate
    return None


def domain_name(path: Path) -> str | None:
    """The ``(domain NAME)`` of a domain file, or None if it cannot be read."""
    from ocplan.pddl.sexpr import read

    try:
        header = read(path.read_text(), str(path))[0].items[1]
        return header.items[1].text
    except Exception:  # an unreadable library file is simply not a match
        return None


def library_domain_file(name: str) -> Path | None:
    """The shipped domain file whose domain is called ``name``."""
    library = shipped_domains_dir()
    if library is None:
        return None
    for candidate in sorted(library.glob("*/domain.pddl")):
        if domain_name(candidate) == name:
            return candidate
    return None


#: The grounding models the oc domain ships (``ocplan train-grounding --kind
#: stacking --scenes 200 --seed 0 --max-components 200``; see
#: ``ocplan.grounding.train.reduce_models``).
GROUNDING_MODELS = "oc/grounding-models.json.gz"


def shipped_grounding_models() -> Path | None:
    """The shipped stacking models file, the default of ``ocplan ground`` and
    ``ocplan plan-scene``, or None when the library is not installed."""
    root = shipped_domains_dir()
    if root is None or not (root / GROUNDING_MODELS).is_file():
        return None
    return root / GROUNDING_MODELS
