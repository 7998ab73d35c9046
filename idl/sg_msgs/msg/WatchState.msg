# One watch of a cell (a condition sgd re-evaluates when a relation it uses
# changes), as rt/sg/<cell>/conditions carries it.

# Unique in the cell; the name the watch service adds and removes it by.
string<=255 name
string condition
# Whether it holds at the message's event.
bool holds
# The event at which it last took this truth (flipped, or was added).
uint64 since_event_number
# It flipped at the message's event.
bool flipped
# Where it comes from: 0 the cell's config, 1 a client of the watch service.
uint8 ORIGIN_CONFIG = 0
uint8 ORIGIN_CLIENT = 1
uint8 origin
