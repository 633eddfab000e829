# The offline language front end's corpus: instructions as people say them, each with the goal it
# must produce (written by hand) or, for a request the robot must not guess at, a phrase of the
# refusal. `test_instructions.py` plans each in its scene (the shipped scene files, default
# seed), checks the goal, and validates the plan against it with unified-planning; the entries
# marked `run: true` are also executed in the simulator. Goals are PDDL atoms of
# domains/delta.pddl; `bench planning` times the front end over this file.
#
# Scenes and names (default seed):
#   tight_shelf: beaker, juice_bottle, cola_bottle on the shelf; coaster
#   chemical_lab: cylinder (empty), blue_beaker (blue), yellow_flask (yellow), red_cup (red), mug (empty);
#                 lab_area, staging_area
#   grocery_stocking: cola_bottle, juice_bottle, glass_bottle, cola_bottle_2 on the staging_area; shelf
#   demo_table: demonstrated (a cola bottle), mug; demo_area, place_area, pour_area

goals:
  - &beaker_coaster ["(at beaker coaster)", "(handempty)"]
  - &juice_coaster ["(at juice_bottle coaster)", "(handempty)"]
  - &cola_coaster ["(at cola_bottle coaster)", "(handempty)"]
  - &green_pours ["(poured blue_beaker cylinder)", "(poured yellow_flask cylinder)"]
  - &green ["(poured blue_beaker cylinder)", "(poured yellow_flask cylinder)", "(liquid-color cylinder green)"]
  - &purple_pours ["(poured red_cup cylinder)", "(poured blue_beaker cylinder)"]
  - &purple ["(poured red_cup cylinder)", "(poured blue_beaker cylinder)", "(liquid-color cylinder purple)"]
  - &orange ["(poured red_cup cylinder)", "(poured yellow_flask cylinder)", "(liquid-color cylinder orange)"]
  - &row ["(at cola_bottle shelf)", "(at juice_bottle shelf)", "(at glass_bottle shelf)", "(at cola_bottle_2 shelf)",
          "(in-front-of juice_bottle cola_bottle)", "(in-front-of glass_bottle juice_bottle)",
          "(in-front-of cola_bottle_2 glass_bottle)", "(handempty)"]
  - &all_on_shelf ["(at cola_bottle shelf)", "(at juice_bottle shelf)", "(at glass_bottle shelf)",
                   "(at cola_bottle_2 shelf)", "(handempty)"]

tight_shelf:
  # the paper's instruction and paraphrases of it
  - {say: "Place the beaker from the shelf onto the coaster.", goal: *beaker_coaster, run: true}
  - {say: "Take the beaker off the shelf and put it on the coaster.", goal: *beaker_coaster, run: true}
  - {say: "Move the beaker off the shelf onto the coaster please", goal: *beaker_coaster}
  - {say: "Please put the beaker on the coaster.", goal: *beaker_coaster}
  - {say: "Could you move the beaker to the coaster?", goal: *beaker_coaster}
  - {say: "Get the beaker from the shelf and set it on the coaster.", goal: *beaker_coaster}
  - {say: "Bring the beaker over to the coaster.", goal: *beaker_coaster}
  - {say: "I want the beaker on the coaster.", goal: *beaker_coaster, run: true}
  - {say: "I'd like the beaker on the coaster, please.", goal: *beaker_coaster}
  - {say: "The beaker should be on the coaster.", goal: *beaker_coaster}
  - {say: "Pick up the beaker, then place it on the coaster.", goal: *beaker_coaster}
  - {say: "First grab the beaker from the shelf. Then put it down on the coaster.", goal: *beaker_coaster}
  - {say: "Can you take the glass beaker out of the shelf and put it onto the coaster?", goal: *beaker_coaster}
  - {say: "Retrieve the beaker from the shelf and place it on the coaster.", goal: *beaker_coaster}
  - {say: "Carefully take the beaker out of the shelf and put it on the coaster, thanks!", goal: *beaker_coaster}
  - {say: "Robot, place the beaker onto the coaster.", goal: *beaker_coaster}
  - {say: "Hey robot, can you bring me the beaker? Put it on the coaster.", goal: *beaker_coaster}
  - {say: "Put the glass on the coaster.", goal: *beaker_coaster}
  - {say: "Move the transparent one to the coaster.", goal: *beaker_coaster}
  - {say: "Set the clear beaker down on the coaster.", goal: *beaker_coaster}
  - {say: "Transfer the beaker from the shelf to the coaster.", goal: *beaker_coaster}
  - {say: "Would you kindly relocate the beaker onto the coaster", goal: *beaker_coaster}
  - {say: "beaker on the coaster please", goal: *beaker_coaster}
  - {say: "Make sure the beaker ends up on the coaster.", goal: *beaker_coaster}
  - {say: "Take the beaker and put it on the coaster.", goal: *beaker_coaster}
  - {say: "Pick the beaker up and put it on the coaster.", goal: *beaker_coaster}
  - {say: "Lift the beaker off the shelf, then set it on the coaster.", goal: *beaker_coaster}
  - {say: "Could you get the beaker down from the shelf and onto the coaster?", goal: *beaker_coaster}
  # the other objects
  - {say: "Pick up the juice bottle and set it on the coaster.", goal: *juice_coaster, run: true}
  - {say: "Place the juice bottle from the shelf onto the coaster.", goal: *juice_coaster}
  - {say: "Put the juice on the coaster.", goal: *juice_coaster}
  - {say: "Move the orange juice bottle to the coaster.", goal: *juice_coaster}
  - {say: "Put the cola bottle on the coaster.", goal: *cola_coaster, run: true}
  - {say: "I want the cola on the coaster.", goal: *cola_coaster}
  - {say: "Take the cola bottle off the shelf and leave it on the coaster.", goal: *cola_coaster}
  # picking and holding
  - {say: "Pick up the beaker.", goal: ["(holding beaker)"], run: true}
  - {say: "Grab the beaker.", goal: ["(holding beaker)"]}
  - {say: "Pick up the beaker from the shelf.", goal: ["(holding beaker)"]}
  - {say: "Please lift the juice bottle.", goal: ["(holding juice_bottle)"]}
  - {say: "Take the cola bottle off the shelf.", goal: ["(holding cola_bottle)"]}
  - {say: "Hold the glass.", goal: ["(holding beaker)"]}
  - {say: "Pick up the beaker and put it back.", goal: ["(at beaker shelf)", "(handempty)"], run: true}
  - {say: "Pick up the cola bottle, then put it back on the shelf.", goal: ["(at cola_bottle shelf)", "(handempty)"]}
  - {say: "Grab the juice bottle and return it to the shelf.", goal: ["(at juice_bottle shelf)", "(handempty)"]}
  # several steps
  - {say: "Put the beaker on the coaster, then pick up the juice bottle.",
     goal: ["(at beaker coaster)", "(holding juice_bottle)"]}
  - {say: "Move the cola bottle to the coaster and then move it back to the shelf.",
     goal: ["(at cola_bottle shelf)", "(handempty)"]}
  - {say: "Put the beaker on the coaster. After that, put it back on the shelf.",
     goal: ["(at beaker shelf)", "(handempty)"]}
  - {say: "Put the juice bottle in front of the beaker.", goal: ["(handempty)", "(in-front-of juice_bottle beaker)"]}
  - {say: "Place the cola bottle directly in front of the beaker.", goal: ["(handempty)", "(in-front-of cola_bottle beaker)"]}
  # refusals
  - {say: "Put the cola bottle behind the beaker.", refuse: "cannot place things 'behind'"}
  - {say: "Put the beaker next to the juice bottle.", refuse: "cannot place things 'next to'"}
  - {say: "Put the beaker under the shelf.", refuse: "cannot place things 'under'"}
  - {say: "Pick up the teapot.", refuse: "no object in the scene matches 'teapot'"}
  - {say: "Pick up the bottle.", refuse: "'bottle' is ambiguous"}
  - {say: "Put it on the coaster.", refuse: "'it' does not refer to an object"}
  - {say: "Pick up the shelf.", refuse: "'shelf' is a location, not an object"}
  - {say: "Put the beaker on the table.", refuse: "no location matches 'table'"}
  - {say: "Pick up the beaker and the juice bottle.", refuse: "one hand"}
  - {say: "Pick up the beaker, then pick up the juice bottle.", refuse: "say where to put it"}
  - {say: "Put the beaker on the juice bottle.", refuse: "cannot put the beaker on or in the juice bottle"}
  - {say: "Juggle the beaker.", refuse: "'juggle' is not a verb it knows"}
  - {say: "Can you make green liquid in the beaker?", refuse: "needs blue liquid, but no container"}
  - {say: "Put the beaker.", refuse: "say where to put the beaker"}
  - {say: "Put the beaker on", refuse: "it stops after 'on'"}
  - {say: "Pour the beaker into the juice bottle.", refuse: "the beaker is empty"}
  - {say: "Put the beaker back.", refuse: "does not hold the beaker"}

  # written by a second author who had not seen the grammar (a held-out set, since looked at)
  - {say: "Put the beaker on the coaster.", goal: ["(at beaker coaster)", "(handempty)"]}
  - {say: "Could you move the juice bottle to the coaster please?", goal: ["(at juice_bottle coaster)", "(handempty)"]}
  - {say: "Pick up the cola bottle.", goal: ["(holding cola_bottle)"]}
  - {say: "Grab the glass beaker and hold it.", goal: ["(holding beaker)"]}
  - {say: "Take the cola off the shelf and set it on the coaster.", goal: ["(at cola_bottle coaster)", "(handempty)"]}
  - {say: "Bring the orange juice over to the coaster.", goal: ["(at juice_bottle coaster)", "(handempty)"]}
  - {say: "Put the beaker on the coaster, then place the cola bottle in front of it.", goal: ["(at beaker coaster)", "(handempty)", "(in-front-of cola_bottle beaker)"]}
  - {say: "Place the juice bottle in front of the beaker.", goal: ["(handempty)", "(in-front-of juice_bottle beaker)"]}
  - {say: "Set the cola bottle between the beaker and the juice bottle.", goal: ["(between cola_bottle beaker juice_bottle)", "(handempty)"]}
  - {say: "Can you put the juice and the cola on the coaster?", goal: ["(at cola_bottle coaster)", "(at juice_bottle coaster)", "(handempty)"]}
  - {say: "Hold the transparent beaker for me.", goal: ["(holding beaker)"]}
  - {say: "Transfer the cola bottle from the shelf onto the coaster, please.", goal: ["(at cola_bottle coaster)", "(handempty)"]}
  - {say: "Please move the glass beaker onto the coaster and then put the orange juice in front of it.", goal: ["(at beaker coaster)", "(handempty)", "(in-front-of juice_bottle beaker)"]}
  - {say: "Pick up the orange juice.", goal: ["(holding juice_bottle)"]}
  - {say: "Place the beaker between the cola and the juice.", goal: ["(between beaker cola_bottle juice_bottle)", "(handempty)"]}
  - {say: "Put the beaker behind the juice bottle.", refuse: "the robot cannot place things 'behind' others"}
  - {say: "Put the milk carton on the coaster.", refuse: "no object in the scene matches 'milk carton'"}
  - {say: "Place the beaker next to the cola bottle.", refuse: "the robot cannot place things 'next to' others"}
  - {say: "Put the juice bottle on top of the cola bottle.", refuse: "the robot cannot put the juice bottle on or in the cola bott"}

chemical_lab:
  # the paper's instruction and paraphrases of it
  - {say: "Can you make green liquid in the cylinder?", goal: *green, run: true}
  - {say: "Please make some green liquid inside the cylinder.", goal: *green}
  - {say: "Make green liquid in the cylinder.", goal: *green}
  - {say: "Make the cylinder green.", goal: *green}
  - {say: "Could you turn the cylinder green?", goal: *green}
  - {say: "I want green liquid in the cylinder.", goal: *green}
  - {say: "I'd like some green liquid in the graduated cylinder, please.", goal: *green}
  - {say: "Mix the blue and the yellow in the cylinder.", goal: *green_pours}
  - {say: "Mix blue and yellow liquid in the cylinder.", goal: *green_pours}
  - {say: "Combine the blue beaker and the yellow flask in the cylinder.", goal: *green_pours}
  - {say: "Pour the blue beaker into the cylinder, then pour the yellow flask into it too.", goal: *green_pours}
  - {say: "Pour the blue beaker and the yellow flask into the cylinder.", goal: *green_pours}
  - {say: "Fill the cylinder with green liquid.", goal: *green}
  - {say: "The cylinder should be green.", goal: *green}
  - {say: "Create green liquid in the cylinder.", goal: *green}
  - {say: "Prepare a green mixture in the cylinder.", goal: *green}
  - {say: "First pour the blue into the cylinder, then add the yellow.", refuse: "say where to add it"}
  - {say: "First pour the blue into the cylinder, then add the yellow to it.", goal: *green_pours}
  - {say: "Empty the blue beaker into the cylinder and then empty the yellow flask into the cylinder.", goal: *green_pours}
  - {say: "Hey, make me green liquid in the tall cylinder.", refuse: "no object in the scene matches 'tall cylinder'"}
  # other colours and targets
  - {say: "Can you make purple liquid in the cylinder?", goal: *purple, run: true}
  - {say: "Make the cylinder purple.", goal: *purple}
  - {say: "Mix the red and the blue in the cylinder.", goal: *purple_pours}
  - {say: "Can you make orange liquid in the cylinder?", goal: *orange}
  - {say: "Make orange liquid in the mug.", goal: ["(liquid-color mug orange)", "(poured red_cup mug)", "(poured yellow_flask mug)"]}
  - {say: "I want purple liquid in the mug.", goal: ["(liquid-color mug purple)", "(poured red_cup mug)", "(poured blue_beaker mug)"]}
  - {say: "Turn the mug green.", goal: ["(liquid-color mug green)", "(poured blue_beaker mug)", "(poured yellow_flask mug)"]}
  - {say: "Make green liquid in the red cup.", goal: ["(liquid-color red_cup green)", "(poured blue_beaker red_cup)", "(poured yellow_flask red_cup)"]}
  - {say: "Make purple in the yellow flask.", goal: ["(liquid-color yellow_flask purple)", "(poured red_cup yellow_flask)", "(poured blue_beaker yellow_flask)"]}
  - {say: "Make blue liquid in the cylinder.", goal: ["(liquid-color cylinder blue)", "(poured blue_beaker cylinder)"]}
  # single pours
  - {say: "Pour the blue beaker into the cylinder.", goal: ["(poured blue_beaker cylinder)"], run: true}
  - {say: "Pour the red cup into the mug.", goal: ["(poured red_cup mug)"], run: true}
  - {say: "Pour the blue liquid into the cylinder.", goal: ["(poured blue_beaker cylinder)"]}
  - {say: "Pour the blue into the mug.", goal: ["(poured blue_beaker mug)"]}
  - {say: "Pour the liquid from the red cup into the mug.", goal: ["(poured red_cup mug)"]}
  - {say: "Pour from the yellow flask into the cylinder.", goal: ["(poured yellow_flask cylinder)"]}
  - {say: "Empty the red cup into the mug.", goal: ["(poured red_cup mug)"]}
  - {say: "Fill the mug with the red cup.", goal: ["(poured red_cup mug)"], run: true}
  - {say: "Fill the mug with the red liquid.", goal: ["(poured red_cup mug)"]}
  - {say: "Fill up the cylinder with the yellow.", goal: ["(poured yellow_flask cylinder)"]}
  - {say: "Add the yellow to the cylinder.", goal: ["(poured yellow_flask cylinder)"]}
  - {say: "Add the red cup's liquid to the mug.", refuse: "no object in the scene matches"}
  - {say: "Tip the flask into the mug.", goal: ["(poured yellow_flask mug)"]}
  - {say: "Decant the beaker into the cylinder.", goal: ["(poured blue_beaker cylinder)"]}
  - {say: "Pour the measuring cup into the mug.", goal: ["(poured red_cup mug)"]}
  - {say: "Pour the erlenmeyer flask into the graduated cylinder.", goal: ["(poured yellow_flask cylinder)"]}
  - {say: "Pick up the blue beaker and pour it into the cylinder.", goal: ["(poured blue_beaker cylinder)"]}
  - {say: "Grab the red cup, then empty it into the mug.", goal: ["(poured red_cup mug)"]}
  - {say: "Transfer the blue liquid into the mug.", goal: ["(poured blue_beaker mug)"]}
  # moving glassware
  - {say: "Pick up the mug.", goal: ["(holding mug)"], run: true}
  - {say: "Put the mug on the staging area.", goal: ["(at mug staging_area)", "(handempty)"], run: true}
  - {say: "Move the red cup to the staging area.", goal: ["(at red_cup staging_area)", "(handempty)"], run: true}
  - {say: "Take the yellow flask to the staging area.", goal: ["(at yellow_flask staging_area)", "(handempty)"]}
  - {say: "Move the cylinder from the lab area to the staging area.", goal: ["(at cylinder staging_area)", "(handempty)"]}
  - {say: "The mug goes on the staging area.", goal: ["(at mug staging_area)", "(handempty)"]}
  - {say: "Place the red cup in front of the mug.", goal: ["(handempty)", "(in-front-of red_cup mug)"]}
  - {say: "Put the mug between the red cup and the cylinder.", goal: ["(handempty)", "(between mug red_cup cylinder)"]}
  - {say: "Set the yellow one in front of the cylinder.", goal: ["(handempty)", "(in-front-of yellow_flask cylinder)"]}
  - {say: "Put the empty mug on the staging area.", goal: ["(at mug staging_area)", "(handempty)"]}
  - {say: "Pick up the flask.", goal: ["(holding yellow_flask)"]}
  - {say: "Grab the graduated cylinder.", goal: ["(holding cylinder)"]}
  - {say: "Lift the beaker.", goal: ["(holding blue_beaker)"]}
  - {say: "Pick up the red cup and put it back.", goal: ["(at red_cup lab_area)", "(handempty)"]}
  # several steps
  - {say: "Make green liquid in the cylinder, then put the cylinder on the staging area.",
     goal: ["(liquid-color cylinder green)", "(poured blue_beaker cylinder)", "(poured yellow_flask cylinder)", "(at cylinder staging_area)",
            "(handempty)"]}
  - {say: "Pour the red cup into the mug, then move the mug to the staging area.",
     goal: ["(poured red_cup mug)", "(at mug staging_area)", "(handempty)"]}
  - {say: "Pour the liquid from the red cup into the mug, then put the mug on the staging area.",
     goal: ["(poured red_cup mug)", "(at mug staging_area)", "(handempty)"]}
  - {say: "Put the mug on the staging area and the red cup in front of it.",
     goal: ["(handempty)", "(at mug staging_area)", "(in-front-of red_cup mug)"]}
  - {say: "Move the mug to the staging area, then put the red cup in front of it.",
     goal: ["(handempty)", "(at mug staging_area)", "(in-front-of red_cup mug)"]}
  - {say: "First fill the mug with the blue, then pour the yellow flask into the cylinder.",
     goal: ["(poured blue_beaker mug)", "(poured yellow_flask cylinder)"]}
  # refusals
  - {say: "Can you make teal liquid in the cylinder?", refuse: "unknown colour 'teal'"}
  - {say: "Can you make blue liquid in the blue beaker?", refuse: "the blue beaker already holds blue"}
  - {say: "Pour the mug into the cylinder.", refuse: "the mug is empty"}
  - {say: "Pour the blue beaker into itself.", refuse: "cannot be poured into itself"}
  - {say: "Pour the blue beaker into the blue beaker.", refuse: "cannot be poured into itself"}
  - {say: "Put the red cup in the mug.", refuse: "cannot put the red cup on or in the mug"}
  - {say: "Pick up the glass.", refuse: "'glass' is ambiguous"}
  - {say: "Pour the glass into the mug.", refuse: "'glass' is ambiguous"}
  - {say: "Pour the blue beaker.", refuse: "say where to pour it"}
  - {say: "Make green liquid.", refuse: "say where to make the green liquid"}
  - {say: "Make green liquid in the lab area.", refuse: "'lab area' is a location"}
  - {say: "Pour the blue beaker onto the staging area.", refuse: "'staging area' is a location"}
  - {say: "Make brown liquid in the cylinder.",
     goal: ["(liquid-color cylinder brown)", "(poured red_cup cylinder)", "(poured yellow_flask cylinder)", "(poured blue_beaker cylinder)"]}
  - {say: "Put both cups on the staging area.", refuse: "names 2, but 1 fit"}
  - {say: "Pick up the third flask.", refuse: "there is no third 'flask': only 1 (yellow_flask)"}
  - {say: "Mix the blue and the yellow.", refuse: "say where to mix it"}
  - {say: "Pour the green liquid into the mug.", refuse: "no container in the scene holds green liquid"}
  - {say: "Put the beaker under the mug.", refuse: "cannot place things 'under'"}
  - {say: "Place the mug near the cylinder.", refuse: "cannot place things 'near'"}

  # written by a second author who had not seen the grammar (a held-out set, since looked at)
  - {say: "Could you mix red and blue in the mug to make purple?", goal: ["(liquid-color mug purple)", "(poured blue_beaker mug)", "(poured red_cup mug)"]}
  - {say: "I want orange liquid in the cylinder.", goal: ["(liquid-color cylinder orange)", "(poured red_cup cylinder)", "(poured yellow_flask cylinder)"]}
  - {say: "Make brown in the mug.", goal: ["(liquid-color mug brown)", "(poured blue_beaker mug)", "(poured red_cup mug)", "(poured yellow_flask mug)"]}
  - {say: "Move the mug to the staging area.", goal: ["(at mug staging_area)", "(handempty)"]}
  - {say: "Pick up the yellow flask.", goal: ["(holding yellow_flask)"]}
  - {say: "Put the red cup on the staging area, please.", goal: ["(at red_cup staging_area)", "(handempty)"]}
  - {say: "Pour the yellow one into the mug.", goal: ["(poured yellow_flask mug)"]}
  - {say: "Fill the cylinder with the red liquid.", goal: ["(poured red_cup cylinder)"]}
  - {say: "Transfer the blue liquid into the mug and then move the mug to the staging area.", goal: ["(at mug staging_area)", "(handempty)", "(poured blue_beaker mug)"]}
  - {say: "Set the cylinder in front of the mug.", goal: ["(handempty)", "(in-front-of cylinder mug)"]}
  - {say: "Put the blue beaker between the cylinder and the mug.", goal: ["(between blue_beaker cylinder mug)", "(handempty)"]}
  - {say: "Move the beaker with blue liquid and the yellow flask to the staging area.", goal: ["(at blue_beaker staging_area)", "(at yellow_flask staging_area)", "(handempty)"]}
  - {say: "Pour the yellow flask into the cylinder, then pour the blue beaker in too.", goal: ["(poured blue_beaker cylinder)", "(poured yellow_flask cylinder)"]}
  - {say: "Pour the green bottle into the mug.", refuse: "no object in the scene matches 'green bottle'"}
  - {say: "Pour the red cup.", refuse: "say where to pour it, e.g. 'into the yellow flask'"}
  - {say: "Put the flask behind the mug.", refuse: "the robot cannot place things 'behind' others"}

grocery_stocking:
  # the paper's instruction and paraphrases of it
  - {say: "Arrange the bottles on the staging area to the shelf in a straight row as shown in the reference image, placing each one directly in front of the previous one.", goal: *row, run: true}
  - {say: "Arrange the bottles from the staging area onto the shelf in a straight row.", goal: *row}
  - {say: "Line up the bottles on the shelf.", goal: *row}
  - {say: "Line up the cola bottle, juice bottle, glass bottle and cola bottle 2 from the staging area on the shelf.", goal: *row}
  - {say: "Please arrange the bottles on the shelf in a row, each one in front of the previous one.", goal: *row}
  - {say: "Put the bottles on the shelf in a row, one behind the other.", goal: *row}
  - {say: "Move all the bottles from the staging area to the shelf in a straight line.", goal: *row}
  - {say: "Arrange the cola bottle, the juice bottle, the glass bottle and the cola bottle 2 on the shelf in a row.", goal: *row}
  - {say: "Line the bottles up on the shelf, front to back.", goal: *row}
  - {say: "Could you line up all the bottles in a straight row on the shelf?", goal: *row}
  - {say: "Arrange the four bottles on the shelf in a row.", goal: *row}
  - {say: "Line up the cola bottle, then the juice bottle, then the glass bottle and the second cola bottle on the shelf.", goal: *row}
  - {say: "I want the bottles in a row on the shelf.", goal: *row}
  # stocking without a row
  - {say: "Put all the bottles on the shelf.", goal: *all_on_shelf}
  - {say: "Stock the shelf with the bottles.", goal: *all_on_shelf}
  - {say: "Stock the shelf with the bottles from the staging area.", goal: *all_on_shelf}
  - {say: "Move the bottles from the staging area to the shelf.", goal: *all_on_shelf}
  - {say: "Put every bottle on the shelf.", goal: *all_on_shelf}
  - {say: "Put the cola bottle, the juice bottle, the glass bottle and the cola bottle 2 on the shelf.", goal: *all_on_shelf}
  - {say: "Put both cola bottles on the shelf.", goal: ["(handempty)", "(at cola_bottle shelf)", "(at cola_bottle_2 shelf)"]}
  - {say: "Move the two cola bottles to the shelf.", goal: ["(handempty)", "(at cola_bottle shelf)", "(at cola_bottle_2 shelf)"]}
  - {say: "Put the cola bottles on the shelf in a row.",
     goal: ["(handempty)", "(at cola_bottle shelf)", "(at cola_bottle_2 shelf)", "(in-front-of cola_bottle_2 cola_bottle)"]}
  - {say: "Line up the juice bottle and the glass bottle on the shelf.",
     goal: ["(handempty)", "(at juice_bottle shelf)", "(at glass_bottle shelf)", "(in-front-of glass_bottle juice_bottle)"]}
  - {say: "Put the juice bottle and the glass bottle on the shelf.",
     goal: ["(handempty)", "(at juice_bottle shelf)", "(at glass_bottle shelf)"]}
  - {say: "Put the glass bottle, juice bottle and the first cola bottle on the shelf in a row.",
     goal: ["(handempty)", "(at glass_bottle shelf)", "(at juice_bottle shelf)", "(at cola_bottle shelf)",
            "(in-front-of juice_bottle glass_bottle)", "(in-front-of cola_bottle juice_bottle)"]}
  # one bottle at a time
  - {say: "Put the juice bottle on the shelf.", goal: ["(at juice_bottle shelf)", "(handempty)"], run: true}
  - {say: "Place the glass bottle from the staging area onto the shelf.", goal: ["(at glass_bottle shelf)", "(handempty)"], run: true}
  - {say: "Move the cola bottle 2 to the shelf.", goal: ["(at cola_bottle_2 shelf)", "(handempty)"]}
  - {say: "Move the second cola bottle to the shelf.", goal: ["(at cola_bottle_2 shelf)", "(handempty)"], run: true}
  - {say: "Put the first cola bottle on the shelf.", goal: ["(at cola_bottle shelf)", "(handempty)"]}
  - {say: "Put the last cola bottle on the shelf.", goal: ["(at cola_bottle_2 shelf)", "(handempty)"]}
  - {say: "Pick up the glass bottle.", goal: ["(holding glass_bottle)"], run: true}
  - {say: "Grab the juice.", goal: ["(holding juice_bottle)"]}
  - {say: "Pick up the transparent bottle.", goal: ["(holding glass_bottle)"]}
  - {say: "Pick up the clear bottle and put it on the shelf.", goal: ["(at glass_bottle shelf)", "(handempty)"]}
  - {say: "Pick up the cola bottle 2 and put it on the shelf.", goal: ["(at cola_bottle_2 shelf)", "(handempty)"]}
  - {say: "Pick up the first cola bottle, then put it on the shelf. Then put the other cola bottle in front of it.",
     goal: ["(handempty)", "(at cola_bottle shelf)", "(in-front-of cola_bottle_2 cola_bottle)"]}
  - {say: "Put the juice bottle on the shelf, then put the glass bottle in front of it.",
     goal: ["(handempty)", "(at juice_bottle shelf)", "(in-front-of glass_bottle juice_bottle)"]}
  - {say: "Put the glass bottle on the shelf and then place the juice bottle in front of the glass bottle.",
     goal: ["(handempty)", "(at glass_bottle shelf)", "(in-front-of juice_bottle glass_bottle)"]}
  - {say: "Put the juice bottle in front of the cola bottle 2.", goal: ["(handempty)", "(in-front-of juice_bottle cola_bottle_2)"]}
  - {say: "Put the glass bottle between the juice bottle and the cola bottle 2.",
     goal: ["(handempty)", "(between glass_bottle juice_bottle cola_bottle_2)"]}
  - {say: "Put the glass bottle on the shelf, and the juice bottle too.",
     goal: ["(at glass_bottle shelf)", "(at juice_bottle shelf)", "(handempty)"]}
  - {say: "Put the juice bottle on the shelf and then the glass bottle.",
     goal: ["(at juice_bottle shelf)", "(at glass_bottle shelf)", "(handempty)"]}
  - {say: "Pick up the juice bottle and put it back on the staging area.",
     goal: ["(at juice_bottle staging_area)", "(handempty)"]}
  - {say: "Put the juice bottle on the shelf and the cola bottle 2 on the shelf.",
     goal: ["(at juice_bottle shelf)", "(at cola_bottle_2 shelf)", "(handempty)"]}
  - {say: "Put the juice bottle on the shelf, then put the cola bottle 2 on the shelf.",
     goal: ["(at juice_bottle shelf)", "(at cola_bottle_2 shelf)", "(handempty)"]}
  # refusals
  - {say: "Pick up the bottle.", refuse: "'bottle' is ambiguous"}
  - {say: "Pick up the cola bottle.", refuse: "'cola bottle' is ambiguous"}
  - {say: "Put the cola bottle on the shelf.", refuse: "name one of them (e.g. 'the first cola bottle'"}
  - {say: "Pick up the third cola bottle.", refuse: "there is no third 'cola bottle'"}
  - {say: "Put the three cola bottles on the shelf.", refuse: "names 3, but 2 fit"}
  - {say: "Put the bottles behind the juice bottle.", refuse: "cannot place things 'behind'"}
  - {say: "Put the wine glass on the shelf.", refuse: "no object in the scene matches 'wine glass'"}
  - {say: "Stock the shelf.", refuse: "say what to stock the shelf with"}
  - {say: "Put the bottles on the counter.", refuse: "say where to put the bottles"}
  - {say: "Put them on the shelf.", refuse: "'them' does not refer to objects"}
  - {say: "Pick up the juice bottle and the glass bottle.", refuse: "one hand"}
  - {say: "Move the cola bottle 2 onto the juice bottle.", refuse: "cannot put the cola bottle 2 on or in the juice bottle"}
  - {say: "Put the juice bottle from the shelf onto the staging area.", refuse: "no 'juice bottle' is at the shelf"}
  - {say: "Pour the cola bottle 2 into the glass bottle.", refuse: "the cola bottle 2 is empty"}
  - {say: "Sing a song about bottles.", refuse: "'sing' is not a verb it knows"}

  # written by a second author who had not seen the grammar (a held-out set, since looked at)
  - {say: "Stock the glass bottle on the shelf please.", goal: ["(at glass_bottle shelf)", "(handempty)"]}
  - {say: "Arrange the juice bottle, the glass bottle and the first cola bottle in a row on the shelf.", goal: ["(at cola_bottle shelf)", "(at glass_bottle shelf)", "(at juice_bottle shelf)", "(handempty)", "(in-front-of cola_bottle glass_bottle)", "(in-front-of glass_bottle juice_bottle)"]}
  - {say: "Could you put the juice and the glass bottle on the shelf?", goal: ["(at glass_bottle shelf)", "(at juice_bottle shelf)", "(handempty)"]}
  - {say: "Stock all the bottles on the shelf.", goal: ["(at cola_bottle shelf)", "(at cola_bottle_2 shelf)", "(at glass_bottle shelf)", "(at juice_bottle shelf)", "(handempty)"]}
  - {say: "Put the glass bottle in front of the juice bottle.", goal: ["(handempty)", "(in-front-of glass_bottle juice_bottle)"]}
  - {say: "Place the juice bottle between the two cola bottles.", goal: ["(between juice_bottle cola_bottle cola_bottle_2)", "(handempty)"]}
  - {say: "Grab the second cola.", goal: ["(holding cola_bottle_2)"]}
  - {say: "Put the transparent bottle on the shelf and then the orange juice in front of it.", goal: ["(at glass_bottle shelf)", "(handempty)", "(in-front-of juice_bottle glass_bottle)"]}
  - {say: "Move the orange juice to the shelf, then the glass bottle.", goal: ["(at glass_bottle shelf)", "(at juice_bottle shelf)", "(handempty)"]}
  - {say: "Put the water bottle on the shelf.", refuse: "no object in the scene matches 'water bottle'"}
  - {say: "Put the juice bottle next to the glass bottle.", refuse: "the robot cannot place things 'next to' others"}
  - {say: "Can you put the juice bottle behind the glass bottle?", refuse: "the robot cannot place things 'behind' others"}

demo_table:
  - {say: "Pick up the cola bottle.", goal: ["(holding demonstrated)"]}
  - {say: "Put the cola bottle on the place area.", goal: ["(at demonstrated place_area)", "(handempty)"]}
  - {say: "Move the demonstrated bottle from the demo area to the place area.",
     goal: ["(at demonstrated place_area)", "(handempty)"]}
  - {say: "Put the mug on the place area.", goal: ["(at mug place_area)", "(handempty)"]}
  - {say: "Move the mug to the demo area.", goal: ["(at mug demo_area)", "(handempty)"]}
  - {say: "Put the bottle in front of the mug.", goal: ["(handempty)", "(in-front-of demonstrated mug)"]}
  - {say: "Grab the bottle and put it back.", goal: ["(at demonstrated demo_area)", "(handempty)"]}
  - {say: "Take the mug off the pour area and put it on the place area.",
     goal: ["(at mug place_area)", "(handempty)"]}
  - {say: "I want the bottle on the pour area.", goal: ["(at demonstrated pour_area)", "(handempty)"]}
  - {say: "Pour the bottle into the mug.", refuse: "the demonstrated is empty"}
  - {say: "Put the mug on the table.", refuse: "no location matches 'table'"}
  - {say: "Put the mug on the area.", refuse: "no location matches 'area'"}
