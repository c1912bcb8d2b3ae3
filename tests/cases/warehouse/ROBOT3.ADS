# CTCT ADS auto-generated

ROBOT3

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
0     35  1
1     33  2
1     35  3
2     33  4
3     35  5
4     33  6
5     33  7
6     33  8
6     35  9
7     33  10
8     33  11
9     35  12
10    33  12
11    33  13
12    33  14
13    35  15
14    33  16
15    35  17
16    33  17
17    33  18
18    35  19
19    35  20
20    37  21
21    35  22
22    35  23
23    35  24
