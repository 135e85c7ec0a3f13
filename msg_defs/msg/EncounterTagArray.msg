# A batch of encounter tags.
# Units: seconds for all times.

builtin_interfaces/Time stamp   # sim time at which the batch was published
EncounterTag[] tags             # encounter tags in this batch
