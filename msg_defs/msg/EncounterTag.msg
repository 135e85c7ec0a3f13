# One encounter seen by one biobot.
# Units: seconds for all times.

builtin_interfaces/Time stamp   # sim time of the contact onset
uint32 observer                 # id of the biobot that publishes this tag
uint32 observed                 # id of the biobot it met
