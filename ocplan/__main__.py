from ocplan.cli import main

main()
