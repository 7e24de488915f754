"""``python -m aiobt.loggers LOG [--chrome OUT]``: print a ``.btlog``, or convert it to a
Chrome/Perfetto trace."""

from __future__ import annotations

import sys

from .btlog import main

sys.exit(main())
