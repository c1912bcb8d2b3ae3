# CTCT ADS auto-generated

ROBOT1

State size (State set will be (0,1....,size-1)):
# <-- Enter state size, in range 0 to 2000000, on line below.
34

Marker states:
# <-- Enter marker states, one per line.
# To mark all states, enter *.
# If no marker states, leave line blank.
# End marker list with blank line.
33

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
0     15  1
1     15  3
1     17  2
2     17  4
3     15  5
4     17  6
5     17  7
6     15  8
7     17  9
8     15  10
9     17  10
10    17  11
11    17  12
12    15  13
13    15  14
14    13  15
15    13  16
16    13  17
16    15  18
17    13  19
18    15  20
19    13  21
20    13  22
21    13  23
21    15  24
22    13  25
23    13  26
24    15  27
25    13  27
26    13  28
27    13  29
28    15  30
29    13  31
30    15  32
31    13  32
32    15  33
