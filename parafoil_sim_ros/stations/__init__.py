"""The stations people use while flying: the trainee's console and page (``parafoil-console``,
``parafoil-trainer``) and the instructor's station (``parafoil-instructor``). They speak to the node
over DDS or its live view only."""
