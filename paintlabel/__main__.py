from paintlabel.cli import main

main()
