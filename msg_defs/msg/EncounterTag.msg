# One encounter seen by one biobot.
# Units: seconds for all times.

builtin_interfaces/Time stamp   # sim time of the contact onset
uint32 observer                 # id of the biobot that publishes this tag
uint32 observed                 # id of the biobot it met
uint8[16] mac                   # keyed BLAKE2b MAC (RFC 7693) of (stamp, observer, observed) under the run's
                                # tag key, 16 bytes (protocol/tag_auth.py); all zeros when tags are not authenticated
