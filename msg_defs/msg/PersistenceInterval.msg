# One bar of a persistence barcode.
# Filtration values are in seconds because the event metric is in s.

uint8 dimension                 # homology dimension of the bar (0 or 1)
float64 birth                   # s, filtration value at which the bar is born
float64 death                   # s, filtration value at which the bar dies; +inf for a bar that never dies
