"""`python3 -m skelform.batch -- ...`: the batch command without Blender (OFF/OBJ in, no PNG/GLB)."""

import sys

from . import main

sys.exit(main())
