;; A round bin (a cylinder) with a lid tilted about x: not a class of the package.
(defclass mini-bin-object :super cascaded-link :slots ())
(defmethod mini-bin-object
  (:init (&rest args &key (name "mini-trash-bin") &allow-other-keys)
   (let ((can (make-cylinder 150 400)) (lid (make-cube 320 320 10)) link)
     (send-super :init :name name)
     (send lid :locate #f(0 0 405))
     (send lid :rotate (deg2rad 8) :x)
     (send can :assoc lid)  ; bodyset-link attaches only its first body
     (setq link (instance bodyset-link :init (make-cascoords) :bodies (list can lid) :name :mini-bin-body))
     (send self :assoc link)
     (setq links (list link))
     (send self :init-ending)
     self)))

(defun mini-bin (&rest args) (instance* mini-bin-object :init args))
