import sys

from swarm_topo_ros.cli import main

sys.exit(main())
