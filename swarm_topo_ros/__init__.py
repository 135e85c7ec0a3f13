"""swarm_topo_ros: topological mapping from encounter events of an emulated biobot swarm."""

__version__ = "0.1.0"
