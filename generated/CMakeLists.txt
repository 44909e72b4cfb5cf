# generated/: emitted equations of motion (filled in by the generator work).
