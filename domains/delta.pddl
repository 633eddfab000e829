; DeLTa primitive actions for a single-arm robot with an eye-in-hand camera.
; STRIPS with typing, so that every PDDL tool (Fast Downward, pyperplan, validators) reads it.
; Parameters named ?cur-* are bound from the current state (the location the camera faces, the
; location an object stands at or was picked from); the others are given by the planner.
; See domains/README.md.
(define (domain delta)
  (:requirements :strips :typing)
  (:types item location)
  (:predicates
    (facing ?l - location)                 ; the camera faces location ?l
    (home-view ?l - location)              ; ?l is the view of the initial pose
    (arm-ready)                            ; the joint configuration suits perception and manipulation
    (handempty)                            ; nothing in the gripper
    (holding ?o - item)                    ; ?o is in the gripper
    (at ?o - item ?l - location)           ; ?o stands at ?l
    (saved ?o - item)                      ; ?o's pose is saved in the robot's memory
    (mapped ?l - location)                 ; a collision map of ?l has been built
    (picked-from ?o - item ?l - location)  ; ?o was picked up at ?l
    (container ?o - item)                  ; ?o has an opening (can be poured from and into)
    (poured ?s - item ?d - item)           ; ?s has been poured into ?d
    (in-front-of ?o - item ?r - item)      ; ?o stands directly in front of ?r
    (between ?o - item ?a - item ?b - item)) ; ?o stands between ?a and ?b

  (:action initpose
    :parameters (?cur-view - location ?cur-home - location)
    :precondition (and (facing ?cur-view) (home-view ?cur-home))
    :effect (and (not (facing ?cur-view)) (facing ?cur-home) (arm-ready)))

  (:action face
    :parameters (?l - location ?cur-view - location)
    :precondition (and (arm-ready) (facing ?cur-view))
    :effect (and (not (facing ?cur-view)) (facing ?l)))

  (:action lookforat
    :parameters (?l - location)
    :precondition (and (arm-ready) (facing ?l))
    :effect (mapped ?l))

  (:action lookfor
    :parameters (?o - item ?cur-loc - location)
    :precondition (and (arm-ready) (at ?o ?cur-loc) (facing ?cur-loc))
    :effect (and (saved ?o) (mapped ?cur-loc)))

  (:action pick
    :parameters (?o - item ?cur-loc - location)
    :precondition (and (handempty) (arm-ready) (at ?o ?cur-loc) (saved ?o) (facing ?cur-loc) (mapped ?cur-loc))
    :effect (and (not (handempty)) (not (at ?o ?cur-loc)) (holding ?o) (picked-from ?o ?cur-loc)))

  (:action pour
    :parameters (?s - item ?d - item ?cur-loc - location)
    :precondition (and (holding ?s) (arm-ready) (container ?s) (container ?d) (at ?d ?cur-loc) (saved ?d)
                       (facing ?cur-loc) (mapped ?cur-loc))
    :effect (and (poured ?s ?d) (not (arm-ready))))

  (:action placeback
    :parameters (?o - item ?cur-loc - location)
    :precondition (and (holding ?o) (arm-ready) (picked-from ?o ?cur-loc))
    :effect (and (not (holding ?o)) (not (picked-from ?o ?cur-loc)) (handempty) (at ?o ?cur-loc) (saved ?o)))

  (:action place
    :parameters (?o - item ?l - location ?cur-loc - location)
    :precondition (and (holding ?o) (arm-ready) (facing ?l) (mapped ?l) (picked-from ?o ?cur-loc))
    :effect (and (not (holding ?o)) (not (picked-from ?o ?cur-loc)) (handempty) (at ?o ?l) (saved ?o)))

  (:action placeinfront
    :parameters (?o - item ?r - item ?cur-loc - location ?cur-from - location)
    :precondition (and (holding ?o) (arm-ready) (at ?r ?cur-loc) (saved ?r) (facing ?cur-loc) (mapped ?cur-loc)
                       (picked-from ?o ?cur-from))
    :effect (and (not (holding ?o)) (not (picked-from ?o ?cur-from)) (handempty) (at ?o ?cur-loc) (saved ?o)
                 (in-front-of ?o ?r)))

  (:action placebetween
    :parameters (?o - item ?a - item ?b - item ?cur-loc - location ?cur-from - location)
    :precondition (and (holding ?o) (arm-ready) (at ?a ?cur-loc) (at ?b ?cur-loc) (saved ?a) (saved ?b)
                       (facing ?cur-loc) (mapped ?cur-loc) (picked-from ?o ?cur-from))
    :effect (and (not (holding ?o)) (not (picked-from ?o ?cur-from)) (handempty) (at ?o ?cur-loc) (saved ?o)
                 (between ?o ?a ?b)))
)
