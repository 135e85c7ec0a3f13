# State of one phase of the controller schedule.
# Units: seconds for all times.

std_msgs/Header header          # stamp = sim time at which this was published; frame_id empty
uint32 index                    # 0-based phase index
string name                     # phase name, e.g. "I"
string motion                   # NM, WF or RW
float64 tau_exit                # s, inf for WF
float64 t_start                 # s sim time
float64 t_end                   # s planned end, inf if open-ended
uint32 n_switched               # biobots that accepted the new tau_exit
uint32 n_failed                 # biobots that refused or did not answer
bool finished                   # true once the whole schedule has ended
