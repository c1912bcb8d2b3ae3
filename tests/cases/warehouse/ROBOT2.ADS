# CTCT ADS auto-generated

ROBOT2

State size (State set will be (0,1....,size-1)):
# <-- Enter state size, in range 0 to 2000000, on line below.
25

Marker states:
# <-- Enter marker states, one per line.
# To mark all states, enter *.
# If no marker states, leave line blank.
# End marker list with blank line.
24

Vocal states:
# <-- Enter vocal output states, one per line.
# Format: State  Vocal_Output.  Vocal_Output in range 10 to 99.
# Example: 0 10
# If no vocal states, leave line blank.
# End vocal list with blank line.

Transitions:
# <-- Enter transition triple, one per line.
# Format: Exit_(Source)_State  Transition_Label  Entrance_(Target)_State.
# Transition_Label in range 0 to 9999.
# Example: 2 0 1 (for transition labeled 0 from state 2 to state 1).
0     25  1
1     23  2
2     23  3
3     23  4
4     23  5
5     25  6
6     25  7
7     27  8
8     25  10
8     27  9
9     27  11
10    25  12
11    27  13
12    25  15
12    27  14
13    25  16
14    27  17
15    25  18
16    25  19
17    27  19
18    27  20
19    25  21
20    27  22
21    25  23
22    27  23
23    25  24
