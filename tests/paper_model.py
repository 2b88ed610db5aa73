"""The paper's model for tests whose scenario (which mode is critical, how many rows a method
needs) was written for it: the overrides of rotornlp.paper_model under the names the tests
use."""

from rotornlp.paper_model import (
    BOX_HEIGHT_M as MAIN_BOX_HEIGHT,
)
from rotornlp.paper_model import (
    DISTRIBUTED_MASS_KG_M as MAIN_DISTRIBUTED,
)
from rotornlp.paper_model import (
    LUMPED_ROOT_MASS_KG as MAIN_LUMPED,
)
from rotornlp.paper_model import (
    MODEL_OVERRIDES as MAIN_OVERRIDES,
)
from rotornlp.paper_model import (
    PROBLEM_OVERRIDES as PAPER_PROBLEM,
)
from rotornlp.paper_model import (
    WALL_THICKNESS_M as MAIN_WALLS,
)

#: the same as command-line arguments (--set PATH=VALUE ...)
PAPER_SET = [arg for item in PAPER_PROBLEM for arg in ("--set", item)]

__all__ = ["MAIN_BOX_HEIGHT", "MAIN_DISTRIBUTED", "MAIN_LUMPED", "MAIN_OVERRIDES",
           "MAIN_WALLS", "PAPER_PROBLEM", "PAPER_SET"]
