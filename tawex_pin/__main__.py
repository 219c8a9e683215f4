from tawex_pin.cli import main
import sys
sys.exit(main())
