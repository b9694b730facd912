import sys

from hisnet.faces.cli import main

sys.exit(main())
