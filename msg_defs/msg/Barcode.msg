# Persistence barcode estimated by the base station from encounter tags.
# Units: seconds for all times and filtration values.

std_msgs/Header header          # stamp = sim time at which the estimate was made; frame_id empty
float64 window_start            # s, first event time used
float64 window_end              # s, last event time used
uint32 n_events_window          # events in the window
uint32 n_events                 # events used (subsampled, witnesses)
uint32 n_landmarks              # landmarks of the lazy witness complex
uint8 nu                        # lazy witness parameter
float64 persistence_threshold   # s; bars at least this long are persistent
float64 filtration_end          # s; largest finite filtration value
PersistenceInterval[] intervals # dims 0 and 1
uint32[] betti                  # persistent Betti numbers, index = dimension
string verdict                  # "confident" or "undetermined" (then see reasons)
float64 confidence              # in [0, 1]; >= 0.5 exactly when verdict is "confident"
string[] reasons                # why undetermined, e.g. "features not separated from noise"
uint32[] previous_betti         # Betti numbers of the disjoint confirming window before (empty: none); a
                                # confident WF estimate whose confirming window had fewer is a growing
                                # trace: at least these boundary circles (topology/significance.py grown_trace)
string phase                    # controller phase name when computed ("" if none)
string motion                   # NM / WF / RW / "" (none)
bool phase_end                  # true if published at the end of a controller phase
uint64 tags_received            # cumulative tags received by the base station
uint64 tags_dropped             # malformed tags counted and dropped
uint64 tags_admitted            # cumulative tags admitted into the map (both tags of each corroborated encounter)
uint64 tags_excess              # admitted tags beyond the emulator's tags_published at a confirmed time (0 normally)
string[] rejected_reasons       # why tags were refused (docs/ros_graph.md "Tag admission"); parallel to rejected_counts
uint64[] rejected_counts        # cumulative tags refused for each reason (malformed ones are also in tags_dropped)
