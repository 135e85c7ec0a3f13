# The emulator's lossless-accounting heartbeat.
# Units: seconds for all times.

builtin_interfaces/Time stamp   # sim time
uint64 tags_published           # cumulative tags published by all biobots up to and including stamp
uint32 n_agents                 # number of biobots in the swarm
float64 hold_until              # s; sim time the emulator will not pass until released (inf if none)
