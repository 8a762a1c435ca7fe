import sys

from lspbd.plot import main

sys.exit(main(sys.argv))
