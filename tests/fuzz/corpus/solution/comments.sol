"a comment"
* another
0 0
2 1 3 3 4
