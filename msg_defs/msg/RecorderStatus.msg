# The recorder's progress: what its bag holds (the emulator's recorder hold, the launcher's check of the bag).
# Units: seconds for all times.

builtin_interfaces/Time stamp   # sim time through which the bag holds every published tag (0 before any is confirmed)
uint64 tags_recorded            # /encounter_tags messages written to the bag
uint64 tags_published           # tags_published of the newest /swarm/status written to the bag
uint64 statuses_recorded        # /swarm/status messages written to the bag
uint64 barcodes_recorded        # /barcodes messages written to the bag
bool closed                     # true once the bag is closed (the last message of the recorder)
