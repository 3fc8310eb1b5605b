"""``swbench`` with the hostile test plugin registered: ``python run_with_hostile.py run ...``."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import hostile_plugin  # noqa: E402
from swbench import cli, registry  # noqa: E402

registry.register(hostile_plugin.Hostile)
sys.exit(cli.main(sys.argv[1:]))
