"""`python3 -m skelform.batch -- ...`: the batch command without Blender (OFF/OBJ in, no PNG/GLB);
`python3 -m skelform.batch merge-reports --output DIR [REPORT...]`: one report.json from shards'."""

import sys

from . import main

if len(sys.argv) > 1 and sys.argv[1] == "merge-reports":
    from .report_merge import main as merge_main

    sys.exit(merge_main(sys.argv[2:]))
sys.exit(main())
