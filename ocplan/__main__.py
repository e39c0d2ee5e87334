from ocplan.entry import main

main()
